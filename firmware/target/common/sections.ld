/* Sections of every damperctl Cortex-M4F image; the board's script gives MEMORY (FLASH, RAM).
 * Budgets: the flash image must fit 64 KiB of flash and 16 KiB of RAM (static data + stack),
 * whatever the part has; the link fails otherwise (tools/size_report.py reads FLASH_BUDGET and
 * RAM_BUDGET from the image and prints the figures). An image that is never flashed may link with
 * its own flash budget (-Wl,--defsym,DAMPERCTL_FLASH_BUDGET=N: the PIL image, which carries the
 * emulator board's two frame links beside the same firmware). */
ENTRY(Reset_Handler)

FLASH_BUDGET = DEFINED(DAMPERCTL_FLASH_BUDGET) ? DAMPERCTL_FLASH_BUDGET : 64K;
RAM_BUDGET = 16K;
STACK_SIZE = 4K;

SECTIONS
{
    .isr_vector : ALIGN(4)
    {
        KEEP(*(.isr_vector))
    } > FLASH

    .text : ALIGN(4)
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : ALIGN(4)
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    .data : ALIGN(4)
    {
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    _sidata = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        _sbss = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM

    .stack (NOLOAD) : ALIGN(8)
    {
        _sstack = .;
        . = . + STACK_SIZE;
        . = ALIGN(8);
        _estack = .;
    } > RAM

    _flash_used = LOADADDR(.data) + SIZEOF(.data) - ORIGIN(FLASH);
    _ram_used = _estack - ORIGIN(RAM);
    ASSERT(_flash_used <= FLASH_BUDGET, "damperctl: flash budget (FLASH_BUDGET) exceeded")
    ASSERT(_ram_used <= RAM_BUDGET, "damperctl: RAM budget of 16 KiB exceeded")
}

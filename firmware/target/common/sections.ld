/* Sections of every damperctl Cortex-M4F image; the board's script gives MEMORY (FLASH, RAM).
 * Budgets (issue 5): the image must fit 64 KiB of flash and 16 KiB of RAM (static data + stack),
 * whatever the part has; the link fails otherwise (tools/size_report.py prints the figures). */
ENTRY(Reset_Handler)

FLASH_BUDGET = 64K;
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
    ASSERT(_flash_used <= FLASH_BUDGET, "damperctl: flash budget of 64 KiB exceeded")
    ASSERT(_ram_used <= RAM_BUDGET, "damperctl: RAM budget of 16 KiB exceeded")
}

/* QEMU mps2-an386: code (the "flash" of this image) in ZBT SSRAM1 at 0, data in SSRAM2 at
 * 0x20000000. Same layout and budgets as the STM32F407 image (firmware/target/common/sections.ld). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rw)  : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld

/* STM32F407VG: 1 MiB flash at 0x08000000, 128 KiB SRAM1+SRAM2 at 0x20000000 (the 64 KiB CCM at
 * 0x10000000 is not used). The image is budgeted to 64 KiB / 16 KiB (common/sections.ld). */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rw)  : ORIGIN = 0x20000000, LENGTH = 128K
}
INCLUDE sections.ld

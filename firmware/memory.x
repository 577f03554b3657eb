/* The LM3S6965 of QEMU's lm3s6965evb: 256 KiB of flash, 64 KiB of RAM. mps2-an386 maps its code and data memories
   at the same addresses (and larger), so the one layout serves both boards and holds the firmware to the smaller. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM : ORIGIN = 0x20000000, LENGTH = 64K
}

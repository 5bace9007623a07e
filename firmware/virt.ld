/* QEMU's virt: the image (code, constants, .data, .bss, the boot stack) where QEMU loads a
   kernel into its RAM, which starts at 0x40000000. */
MEMORY
{
    image : ORIGIN = 0x40080000, LENGTH = 8M
}

/* STM32H743 (Cortex-M7 with a double-precision FPU), RM0433: the regions the firmware uses. */
MEMORY
{
    /* Flash, bank 1 and 2: code, constants (the baked bank, the replay), the .data image. */
    FLASH : ORIGIN = 0x08000000, LENGTH = 2M
    /* AXI SRAM (D1 domain): .data and .bss, the controller's static among them. */
    RAM   : ORIGIN = 0x24000000, LENGTH = 512K
    /* DTCM: the stack, nothing else. */
    DTCM  : ORIGIN = 0x20000000, LENGTH = 128K
}

/* The stack grows down from the top of the DTCM and must stay in it (painted at boot). */
_stack_start = ORIGIN(DTCM) + LENGTH(DTCM);
_stack_end = ORIGIN(DTCM);

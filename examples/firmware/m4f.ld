/* examples/firmware/m4f.ld -- a minimal Cortex-M4F memory layout (STM32F405-like: 1 MiB flash
 * at 0x08000000, 128 KiB SRAM at 0x20000000). No heap: the script defines no `end` symbol, so
 * a link that pulls in newlib's _sbrk (malloc, printf's buffers ...) fails. */
ENTRY(Reset_Handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
}

_stack_size = 0x2000;               /* 8 KiB main stack, checked against the RAM below */
_estack = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
    .isr_vector : { KEEP(*(.isr_vector)) } > FLASH
    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH
    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
    _sidata = LOADADDR(.data);
    .data : {
        _sdata = .;
        *(.data .data.*)
        . = ALIGN(4);
        _edata = .;
    } > RAM AT > FLASH
    .bss (NOLOAD) : {
        _sbss = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        _ebss = .;
    } > RAM
    ASSERT(_ebss + _stack_size <= _estack, "static data + stack do not fit in RAM")
}

"""The firmware's stack peak under QEMU, before and during the control loop (a gdb script).

QEMU starts with RAM zeroed, so the lowest non-zero word is as deep as the stack has gone (a word the program
wrote as zero can hide up to that word). At the entry of `nffirmware::control_loop` the script reads the set-up's
peak, zeroes the RAM below the stack pointer and, when the loop returns, reads the loop's own peak.

    qemu-system-arm -cpu cortex-m3 -machine lm3s6965evb -nographic -monitor none \\
        -semihosting-config enable=on,target=native -kernel ELF -s -S &
    ENTRY=0x$(llvm-nm -C ELF | sed -n 's/ [tT] nffirmware::control_loop.*//p') \\
        gdb-multiarch -batch -nx -ex "file ELF" -ex "source firmware/stack_peak.py"
"""

import os

import gdb

RAM, TOP = 0x20000000, 0x20010000  # memory.x
BSS = 16  # .bss (12 bytes) starts at RAM: skip it


def deepest(inferior):
    data = bytes(inferior.read_memory(RAM, TOP - RAM))
    for offset in range(BSS, len(data), 4):
        if data[offset : offset + 4] != b"\0\0\0\0":
            return RAM + offset
    return TOP


inferior = gdb.selected_inferior()
gdb.execute("target remote :1234")
gdb.execute(f"break *{os.environ['ENTRY']}")
gdb.execute("continue")
sp = int(gdb.parse_and_eval("$sp")) & 0xFFFFFFFF
low = deepest(inferior)
print(f"stack at the loop's entry: {TOP - sp} bytes; set-up peak {TOP - low} bytes")
inferior.write_memory(RAM + BSS, b"\0" * (sp - 64 - RAM - BSS))
gdb.execute(f"break *{int(gdb.parse_and_eval('$lr')) & 0xFFFFFFFE:#x}")
gdb.execute("continue")
low = deepest(inferior)
print(f"control loop peak: {TOP - low} bytes from the top of RAM, {sp - low} below the loop's caller")
gdb.execute("kill")

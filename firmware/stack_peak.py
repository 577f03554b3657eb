"""The firmware's stack peaks under QEMU, before and during each control loop (a gdb script).

QEMU starts with RAM zeroed, so the lowest non-zero word below the stack is as deep as the stack has gone (a word
the program wrote as zero can hide up to that word). At the entry of each loop the script reads the set-up's peak,
zeroes the RAM below the stack pointer and, when the loop returns, reads the loop's own peak; then it lets the
firmware run to its exit. `scripts/firmware` runs it on every board:

    qemu-system-arm ... -kernel ELF -gdb tcp::PORT -S &
    PORT=PORT LOOPS=pendulum=0x...,robot=0x... RAM=0x20000000 TOP=0x20010000 BSS_END=0x20000010 \\
        gdb-multiarch -batch -nx -ex "file ELF" -ex "source firmware/stack_peak.py"

It prints one `record stack NAME setup=BYTES loop=BYTES` line per loop, in bytes from the top of RAM.
"""

import os

import gdb

RAM, TOP, BSS_END = (int(os.environ[key], 0) for key in ("RAM", "TOP", "BSS_END"))
LOOPS = [item.split("=") for item in os.environ["LOOPS"].split(",")]


def deepest(inferior):
    start = (BSS_END + 3) & ~3
    data = bytes(inferior.read_memory(start, TOP - start))
    for offset in range(0, len(data), 4):
        if data[offset : offset + 4] != b"\0\0\0\0":
            return start + offset
    return TOP


gdb.execute(f"target remote :{os.environ['PORT']}")
inferior = gdb.selected_inferior()
for name, entry in LOOPS:
    gdb.execute(f"tbreak *{entry}")
    gdb.execute("continue")
    sp = int(gdb.parse_and_eval("$sp")) & 0xFFFFFFFF
    setup = TOP - deepest(inferior)
    start = (BSS_END + 3) & ~3
    inferior.write_memory(start, b"\0" * (sp - 64 - start))
    gdb.execute(f"tbreak *{int(gdb.parse_and_eval('$lr')) & 0xFFFFFFFE:#x}")
    gdb.execute("continue")
    print(f"record stack {name} setup={setup} loop={TOP - deepest(inferior)}", flush=True)
gdb.execute("continue")

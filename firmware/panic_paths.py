#!/usr/bin/env python3
"""Which panics a firmware function can reach, from the disassembly of a release build.

Usage: panic_paths.py ELF [--root REGEX] [--known FILE] [--objdump PATH]

Every panic ends in the panic handler `rust_begin_unwind`. The script builds the call graph of direct branches
(`bl`, `b`, conditional branches) between the functions of ELF, walks it from the functions whose demangled name
matches ROOT and prints every call from there into a panicking function of the standard library (one that reaches
the handler: `core::panicking::*`, a slice index failure, float formatting, ...), with the source line of the
branch that guards it. An indirect call (`blx rN`) in a reachable function is reported too: its target is
unknown, so the walk cannot vouch for it.

FILE lists the panic sites accepted for now, one source file (relative to the repository) per line, once per site;
`#` starts a comment. The exit status is 0 if every site found is accepted and there is no indirect call, else 1.
"""

import argparse
import collections
import os
import re
import subprocess
import sys

FUNCTION = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSTRUCTION = re.compile(r"^\s+([0-9a-f]+):\s+(\S+)\s*(.*)$")
TARGET = re.compile(r"0x([0-9a-f]+) <(.+?)(?:\+0x([0-9a-f]+))?>")
LINE = re.compile(r"^; (/\S+?):(\d+)$")
# `llvm-objdump -t`: address, flags, section, size, name.
SYMBOL = re.compile(r"^([0-9a-f]+)\s.*\sF\s+\S+\s+([0-9a-f]+)\s")
HANDLER = "rust_begin_unwind"
REPOSITORY = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def objdump_path():
    sysroot = subprocess.run(["rustc", "--print", "sysroot"], capture_output=True, text=True, check=True).stdout
    host = re.search(r"host: (\S+)", subprocess.run(["rustc", "-vV"], capture_output=True, text=True).stdout)
    return os.path.join(sysroot.strip(), "lib", "rustlib", host.group(1), "bin", "llvm-objdump")


def sizes(objdump, elf):
    """The size of every function symbol, by its address (Thumb's mode bit cleared)."""
    text = subprocess.run([objdump, "-t", elf], capture_output=True, text=True, check=True).stdout
    found = {}
    for row in text.splitlines():
        match = SYMBOL.match(row)
        if match:
            found[int(match.group(1), 16) & ~1] = int(match.group(2), 16)
    return found


def disassemble(objdump, elf):
    """Functions as {name: [(address, mnemonic, operands, innermost line, innermost repository line)]}.

    A function ends where its symbol's size says: the padding after it (Thumb's 0xd4d4 decodes as a `bmi`) is not
    one of its instructions."""
    text = subprocess.run(
        [objdump, "-d", "-l", "--demangle", "--no-show-raw-insn", elf], capture_output=True, text=True, check=True
    ).stdout
    extent = sizes(objdump, elf)
    functions, current, line, own, end = {}, None, None, None, None
    for row in text.splitlines():
        match = FUNCTION.match(row)
        if match:
            current, line, own = match.group(2), None, None
            start = int(match.group(1), 16)
            end = start + extent[start] if extent.get(start) else None
            functions[current] = []
            continue
        match = LINE.match(row)
        if match:
            path = os.path.normpath(match.group(1))
            line = f"{path}:{match.group(2)}"
            if path.startswith(REPOSITORY + os.sep):
                own = f"{os.path.relpath(path, REPOSITORY)}:{match.group(2)}"
            continue
        match = INSTRUCTION.match(row)
        if match and current is not None:
            address = int(match.group(1), 16)
            if end is None or address < end:
                functions[current].append((address, match.group(2), match.group(3), line, own))
    return functions


def branch_target(mnemonic, operands):
    if not (mnemonic.startswith("b") or mnemonic.startswith("cb")) or mnemonic.startswith(("bic", "bfc", "bfi")):
        return None
    match = TARGET.search(operands)
    return (int(match.group(1), 16), match.group(2)) if match else None


def indirect(mnemonic, operands):
    register = operands.split(",")[0].strip()
    return (mnemonic.startswith("blx") and not TARGET.search(operands)) or (
        mnemonic.startswith("bx") and register != "lr"
    )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("elf")
    parser.add_argument("--root", default=r"^nffirmware::(pendulum|robot)_loop\b")
    parser.add_argument("--known")
    parser.add_argument("--objdump")
    args = parser.parse_args()

    functions = disassemble(args.objdump or objdump_path(), args.elf)
    calls = collections.defaultdict(set)
    for name, instructions in functions.items():
        for _, mnemonic, operands, _, _ in instructions:
            target = branch_target(mnemonic, operands)
            if target and target[1] != name:
                calls[name].add(target[1])

    # Functions that reach the handler, by walking the call graph backwards from it.
    callers = collections.defaultdict(set)
    for caller, callees in calls.items():
        for callee in callees:
            callers[callee].add(caller)
    panicking = {name for name in functions if name.endswith(HANDLER)}
    stack = list(panicking)
    while stack:
        for caller in callers[stack.pop()]:
            if caller not in panicking:
                panicking.add(caller)
                stack.append(caller)

    def primitive(name):
        """A panicking function of the standard library: where a panic leaves the code under test."""
        return name in panicking and name.startswith(("core::", "alloc::", "__rustc::"))

    # Functions reachable from the roots, with the caller that first reached each.
    roots = [name for name in functions if re.search(args.root, name)]
    if not roots:
        sys.exit(f"error: no function matches {args.root!r} in {args.elf}")
    parent = {root: None for root in roots}
    queue = collections.deque(roots)
    while queue:
        name = queue.popleft()
        for callee in sorted(calls[name]):
            if callee not in parent and callee in panicking:
                parent[callee] = name
                queue.append(callee)
    # Only calls into panicking functions matter, but the walk needs every callee for the indirect calls.
    reachable = set(roots)
    queue = collections.deque(roots)
    while queue:
        for callee in calls[queue.popleft()]:
            if callee not in reachable:
                reachable.add(callee)
                queue.append(callee)

    sites, unknown = [], []
    for name in sorted(reachable):
        instructions = functions.get(name, [])
        targets = collections.defaultdict(list)
        for address, mnemonic, operands, _, own in instructions:
            target = branch_target(mnemonic, operands)
            if target and target[1] == name:
                targets[target[0]].append((address, own))
        for index, (address, mnemonic, operands, line, own) in enumerate(instructions):
            if indirect(mnemonic, operands):
                unknown.append((name, address, own or line))
            target = branch_target(mnemonic, operands)
            if not target or target[1] == name or not primitive(target[1]) or primitive(name):
                continue
            # The guard: the branches into the straight run of code that ends in this call.
            start = index
            while start > 0 and instructions[start][0] not in targets:
                previous = instructions[start - 1][1]
                if previous in ("b", "b.w", "bx") or previous.startswith("pop"):
                    break
                start -= 1
            guards = [guard for guard in targets.get(instructions[start][0], []) if guard[1]]
            where = [guard[1] for guard in guards] or [own or line]
            sites.append((name, address, target[1], line, where))

    known = collections.Counter()
    if args.known:
        for row in open(args.known, encoding="utf-8"):
            row = row.split("#")[0].strip()
            if row:
                known[row] += 1

    def short(name):
        name = re.sub(r"::h[0-9a-f]{16}\b.*$", "", name)
        for code, text in (("$LT$", "<"), ("$GT$", ">"), ("$u20$", " "), ("$C$", ","), ("..", "::"), ("_$", "$")):
            name = name.replace(code, text)
        return re.sub(r"nalgebra::base::dimension::Const<(\d+)_usize>", r"Const<\1>", name)

    def chain(name):
        names = []
        while name is not None:
            names.append(short(name))
            name = parent.get(name)
        return " <- ".join(names)

    failed = False
    print(f"roots: {', '.join(short(root) for root in roots)}; {len(reachable)} functions reachable")
    for name, address, callee, line, where in sites:
        files = sorted({site.rsplit(":", 1)[0] for site in where if site})
        accepted = bool(files) and all(known[file] > 0 for file in files)
        for file in files:
            known[file] -= accepted
        failed |= not accepted
        print(f"{'known' if accepted else 'NEW'} panic: {short(callee)} at {address:#x} in {chain(name)}")
        print(f"    panics at {line}; guarded at {', '.join(where)}")
    for name, address, line in unknown:
        failed = True
        print(f"indirect call at {address:#x} in {chain(name)} ({line}): its target is not checked")
    for file, count in sorted(known.items()):
        if count > 0:
            print(f"note: {count} accepted site(s) in {file} no longer found: remove them from {args.known}")
    print(f"{len(sites)} panic site(s), {len(unknown)} indirect call(s) reachable: {'FAIL' if failed else 'pass'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())

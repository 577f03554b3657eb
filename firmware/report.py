#!/usr/bin/env python3
"""The firmware's measured numbers: collected into `firmware/measured.json`, and the README's firmware table made
from them, so that the README cannot drift from what `./scripts/firmware` measured.

Usage:
    report.py collect DIR --json OUT.json      # from the outputs scripts/firmware saved in DIR
    report.py check --json firmware/measured.json --readme README.md [--measured OUT.json] [--update]

`collect` reads, for each board, `MACHINE.size.txt` (`llvm-size -A`), `MACHINE.qemu.txt` (the firmware's output)
and `MACHINE.stack.txt` (firmware/stack_peak.py), and `host.txt` (`cargo run --release -p nffirmware`): every line
`record KIND [NAME] key=value ...`. `check` compares a new measurement (`--measured`) with the recorded one, renders
the README's block `<!-- generated: firmware-table -->` from the recorded
numbers and fails if either differs; `--update` records the new measurement and rewrites the README instead.
Instruction counts may differ from the record by their resolution (the SysTick phase under `-icount` varies from run
to run by a tick, a third of an instruction on lm3s6965evb): at most 2 instructions.
"""

import argparse
import difflib
import json
import re
import sys

# machine, core, target
BOARDS = [
    ("lm3s6965evb", "Cortex-M3", "thumbv7m-none-eabi"),
    ("mps2-an386", "Cortex-M4F", "thumbv7em-none-eabihf"),
]
CLOCKS_MHZ = (72, 168)
PERIOD_S = 1e-3  # the control period of both experiments
ROBOT_TARGET = 33_600  # instructions: 20 % of a 1 kHz period at 168 MHz on the Cortex-M4F
PENDULUM_SHARE = 0.02  # of the period at 168 MHz on the Cortex-M4F
# The README's generated block (scripts/readme.py renders it too, and tests/test_readme.py checks it).
BEGIN, END = "<!-- generated: firmware-table -->", "<!-- /generated -->"
RAM_BYTES = 64 * 1024
FLASH_BYTES = 256 * 1024


def records(path):
    """Every `record` line of a file as (kind, fields)."""
    found = []
    with open(path, encoding="utf-8") as text:
        for line in text:
            words = line.split()
            if not words or words[0] != "record":
                continue
            names = [word for word in words[1:] if "=" not in word]
            fields = dict(word.split("=", 1) for word in words[1:] if "=" in word)
            found.append((" ".join(names), fields))
    return found


def number(value):
    if value in ("true", "false"):
        return value == "true"
    for kind in (int, float):
        try:
            return kind(value)
        except ValueError:
            pass
    return value


def collect(directory):
    data = {"boards": {}, "host": {}}
    for machine, core, target in BOARDS:
        sizes = {}
        with open(f"{directory}/{machine}.size.txt", encoding="utf-8") as text:
            for line in text:
                match = re.match(r"^(\.\S+)\s+(\d+)\s+\d+", line)
                if match:
                    sizes[match.group(1)] = int(match.group(2))
        board = {
            "core": core,
            "target": target,
            "flash": sum(sizes.get(s, 0) for s in (".vector_table", ".text", ".rodata")),
            "static_ram": sizes.get(".data", 0) + sizes.get(".bss", 0),
        }
        for kind, fields in records(f"{directory}/{machine}.qemu.txt") + records(f"{directory}/{machine}.stack.txt"):
            values = {key: number(value) for key, value in fields.items()}
            if "output" in values:
                board.setdefault(kind, {}).setdefault("outputs", []).append(values)
            else:
                board.setdefault(kind.split()[0], {}).update(
                    {kind.split()[1]: values} if " " in kind else values
                )
        data["boards"][machine] = board
    for kind, fields in records(f"{directory}/host.txt"):
        values = {key: number(value) for key, value in fields.items()}
        name = kind.split()[-1]
        if kind.startswith("host_"):
            data["host"].setdefault(kind[len("host_") :], []).append(values)
        elif kind.startswith("difference"):
            data["host"].setdefault("difference", {})[name] = values
        elif kind == "size_of":
            data["host"].setdefault("size_of", {})[values["type"]] = values["bytes"]
    return data


def spaced(value):
    """An integer with thin spaces between thousands, as the README writes them."""
    return f"{value:,}".replace(",", " ")


def firmware_gap(data, name):
    """The largest differences of the boards' RMS errors from the host's f32 run of `name`, rad."""
    host = {o["output"]: o for o in data["host"][name]}
    return [
        abs(o[key] - host[o["output"]][f"{key}_f32"])
        for board in data["boards"].values()
        for o in board[name]["outputs"]
        for key in ("tail_rms", "rms")
    ]


def render(data):
    boards = [data["boards"][machine] for machine, _, _ in BOARDS]
    rows = []

    def row(label, cells):
        rows.append(f"| {label} | " + " | ".join(cells) + " |")

    head = [f"{machine} ({core}, `{target}`)" for machine, core, target in BOARDS]
    rows.append("| | " + " | ".join(head) + " |")
    rows.append("|---|" + "---|" * len(BOARDS))
    row("flash (`.vector_table` + `.text` + `.rodata`), of 256 KiB", [f"{spaced(b['flash'])} B" for b in boards])
    row("static RAM (`.data` + `.bss`), of 64 KiB", [f"{spaced(b['static_ram'])} B" for b in boards])
    for name in ("pendulum", "robot"):
        row(
            f"stack peak, {name}: set-up / control loop, of 64 KiB",
            [f"{spaced(b['stack'][name]['setup'])} B / {spaced(b['stack'][name]['loop'])} B" for b in boards],
        )
    for name, unit in (("pendulum", "rad"), ("robot", "rad (joint 1; joint 2)")):
        cells = []
        for b in boards:
            parts = [
                f"{o['tail_rms']}, {o['rms']}, {o['max']}" for o in sorted(b[name]["outputs"], key=lambda o: o["output"])
            ]
            cells.append("; ".join(parts))
        row(f"{name}: last-5-s RMS, whole-run RMS, max error, {unit}", cells)
    for name in ("pendulum", "robot"):
        row(
            f"{name}: instructions per controller step, mean / max (min)",
            [
                f"{spaced(b[name]['instructions_mean'])} / {spaced(b[name]['instructions_max'])} "
                f"({spaced(b[name]['instructions_min'])})"
                for b in boards
            ],
        )
        for mhz in CLOCKS_MHZ:
            cells = []
            for b in boards:
                worst = b[name]["instructions_max"] / (mhz * 1e6)
                cells.append(f"≥ {spaced(round(worst * 1e6))} µs, {100 * worst / PERIOD_S:.1f} %")
            row(f"{name}: longest step at {mhz} MHz, share of the 1 kHz period", cells)
    m4 = data["boards"]["mps2-an386"]
    robot, pendulum = m4["robot"], m4["pendulum"]
    share = pendulum["instructions_max"] / (168e6 * PERIOD_S)
    pendulum_limit = int(PENDULUM_SHARE * 168e6 * PERIOD_S)
    met = lambda ok: "met" if ok else "**not met**"  # noqa: E731
    host = data["host"]
    lines = rows + [
        "",
        f"Targets on the Cortex-M4F at 168 MHz: the robot's step in at most {spaced(ROBOT_TARGET)} instructions "
        f"(20 % of the period): {met(robot['instructions_max'] <= ROBOT_TARGET)} (longest step "
        f"{spaced(robot['instructions_max'])}, mean {spaced(robot['instructions_mean'])}); the pendulum's within 2 % "
        f"({spaced(pendulum_limit)} instructions): {met(pendulum['instructions_max'] <= pendulum_limit)} (longest "
        f"step {spaced(pendulum['instructions_max'])}, {100 * share:.1f} %).",
        "",
        "`f32` against `f64` on the host, seeds 0-4, the largest difference of any output: pendulum "
        f"{host['difference']['pendulum']['tail_rms']:.2g} rad in the last-5-s RMS and "
        f"{host['difference']['pendulum']['rms']:.2g} rad in the whole-run RMS (bound "
        f"{host['difference']['pendulum']['tolerance']:g} rad); robot "
        f"{host['difference']['robot']['tail_rms']:.2g} rad and {host['difference']['robot']['rms']:.2g} rad (bound "
        f"{host['difference']['robot']['tolerance']:g} rad). The firmware against the host's `f32` run of seed 0: "
        + ", ".join(
            f"{name} {max(firmware_gap(data, name)):.2g} rad" for name in ("pendulum", "robot")
        )
        + " at most (the target's `libm` and the host's `std` round differently).",
    ]
    target = m4["size_of"]
    lines += [
        "",
        "Controller state, `core::mem::size_of` on the 32-bit targets (on the x86_64 host in parentheses):",
        "",
        "| | `f32` | `f64` |",
        "|---|---|---|",
    ]
    for name, kind, what in (("pendulum", "Pendulum", "25 rules"), ("robot", "Robot", "256 rules, 2 subsystems")):
        cells = [
            f"{spaced(target[f'{name}_{t}'])} B ({spaced(host['size_of'][f'{kind}Controller<{t}>'])} B)"
            for t in ("f32", "f64")
        ]
        lines.append(f"| `nffirmware::{kind}Controller` ({what}) | " + " | ".join(cells) + " |")
    return "\n".join(lines)


RESOLUTION = 2  # instructions


def drift(recorded, measured, path=""):
    """Where `measured` differs from `recorded` beyond the resolution of instruction counts, as text lines."""
    if isinstance(recorded, dict) and isinstance(measured, dict):
        keys = sorted(set(recorded) | set(measured))
        return [line for key in keys for line in drift(recorded.get(key), measured.get(key), f"{path}.{key}")]
    if isinstance(recorded, list) and isinstance(measured, list) and len(recorded) == len(measured):
        return [line for i, (r, m) in enumerate(zip(recorded, measured)) for line in drift(r, m, f"{path}[{i}]")]
    key = path.rsplit(".", 1)[-1]
    if key == "longest_step":
        # Which step is the longest may change between steps whose counts lie within the resolution.
        return []
    if key.startswith("instructions") and isinstance(recorded, int) and isinstance(measured, int):
        return [] if abs(recorded - measured) <= RESOLUTION else [f"{path}: recorded {recorded}, measured {measured}"]
    return [] if recorded == measured else [f"{path}: recorded {recorded}, measured {measured}"]


def check(data, readme, update):
    with open(readme, encoding="utf-8") as text:
        content = text.read()
    if BEGIN not in content or END not in content:
        sys.exit(f"error: {readme} has no {BEGIN} ... {END} block")
    head, rest = content.split(BEGIN, 1)
    old, tail = rest.split(END, 1)
    new = "\n" + render(data) + "\n"
    if old == new:
        print(f"{readme}: the firmware table matches the measured numbers")
        return 0
    if update:
        with open(readme, "w", encoding="utf-8") as text:
            text.write(head + BEGIN + new + END + tail)
        print(f"{readme}: firmware table updated from the measured numbers")
        return 0
    sys.stdout.writelines(difflib.unified_diff(old.splitlines(True), new.splitlines(True), readme, "measured"))
    print(f"error: {readme}'s firmware table differs from the measured numbers: run ./scripts/firmware --update-readme")
    return 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=["collect", "check"])
    parser.add_argument("directory", nargs="?")
    parser.add_argument("--json", required=True)
    parser.add_argument("--readme")
    parser.add_argument("--update", action="store_true")
    parser.add_argument("--measured", help="a new measurement to compare with the recorded one")
    args = parser.parse_args()
    if args.command == "collect":
        write(args.json, collect(args.directory))
        return 0
    with open(args.json, encoding="utf-8") as text:
        recorded = json.load(text)
    if args.measured:
        with open(args.measured, encoding="utf-8") as text:
            measured = json.load(text)
        changed = drift(recorded, measured)
        if changed and args.update:
            write(args.json, measured)
            recorded = measured
            print(f"{args.json}: recorded the new measurement")
        elif changed:
            print("\n".join(changed))
            print(f"error: the measurement differs from {args.json}: run ./scripts/firmware --update-readme")
            return 1
    return check(recorded, args.readme, args.update)


def write(path, data):
    with open(path, "w", encoding="utf-8") as out:
        json.dump(data, out, indent=1, sort_keys=True)
        out.write("\n")


if __name__ == "__main__":
    sys.exit(main())

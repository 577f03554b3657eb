"""``python -m neurofuzzy``: one fuzzy inference with the inverted pendulum's rule base.

The antecedents are those of DESIGN.md section 5: five TYPE III (b = 2) labels per state, centres
{-pi/6, -pi/12, 0, pi/12, pi/6} and spread pi/12, on the angle x1 and the angular velocity x2 (25 rules). The
consequents are illustrative singletons, and the output is the centre-average defuzzification (10).
"""

from __future__ import annotations

import math

import numpy as np

from neurofuzzy import GridRuleBase, Membership, Shape, __version__

NAMES = ("NB", "NS", "ZE", "PS", "PB")


def pendulum_rule_base() -> GridRuleBase:
    """The pendulum's 5 x 5 grid over (x1, x2), DESIGN.md section 5."""
    shape = Shape.type_iii(2.0)
    spread = math.pi / 12
    labels = [Membership.lr(k * spread, spread, spread, shape) for k in range(-2, 3)]
    return GridRuleBase([0, 1], [labels, labels])


def main() -> None:
    """Print the firing strengths of the strongest rules and the defuzzified output at one state."""
    base = pendulum_rule_base()
    state = np.array([-math.pi / 60, 0.1])
    strengths = base.firing_strengths(state)
    # Illustrative consequents: a PD-like table, u = -(10 l1 + 2 l2) for labels l in {-2, ..., 2}.
    centres = np.array([-(10.0 * (l1 - 2) + 2.0 * (l2 - 2)) for l1, l2 in map(base.rule_labels, range(base.rules))])
    output = float(strengths @ centres / strengths.sum())

    print(f"neurofuzzy {__version__}: one fuzzy inference")
    print(f"rule base: {base!r}")
    print(f"state (x1, x2) = ({state[0]:+.4f}, {state[1]:+.4f})")
    print("strongest rules:")
    for rule in np.argsort(strengths)[::-1][:5]:
        l1, l2 = base.rule_labels(int(rule))
        print(f"  rule {rule:2d}: IF x1 is {NAMES[l1]} AND x2 is {NAMES[l2]}: A = {strengths[rule]:.4f}")
    print(f"sum of firing strengths = {strengths.sum():.4f}")
    print(f"centre-average output (10): u = {output:+.4f}")


if __name__ == "__main__":
    main()

"""The paper's rules and scenes, as typed in examples/paper/ (issue 2, item 7).

The expected terms are built here from SPEC §4 and the paper's templates (5),
(6), (9), (10) and (11), not read from the files: a slip in the files fails.
"""

from __future__ import annotations

from pathlib import Path

from sbl_lang import load
from sbl_lang.terms import And, Atom, Not, Or, Rule, Scene

PAPER = Path(__file__).resolve().parents[2] / "examples" / "paper"

NAMES = (
    "F1", "F2", "F3", "F4", "F1.1.1", "F1.1.2", "F1.2.1", "F1.2.2", "F3.1.1", "F3.1.2",
    "F3.1.X", "F2.1.1", "F2.1.2",
    *(f"F2.1.{i}.r{k}" for k in range(1, 7) for i in (1, 2)),
    "F5.1.1", "F5.1.2",
)  # fmt: skip

present = Atom("white", "%", 0)
red_present = Atom("red", "%", 0)
V1, V2 = 2500, 45  # red's size and y in 4a
CAUSES_5B = (  # SPEC §4 step 4, in the paper's order: Value4..Value9
    Atom("red", "y<", 40), Atom("red", "x>", 60), Atom("red", "<", 2000),
    Atom("white", "y<", 100), Atom("white", "x<", 85), Atom("white", ">", 3000),
)  # fmt: skip


def split(name: str, c0: Atom, cx: Atom, action: str, p0: Atom, px: Atom) -> list[Rule]:
    """Template (5)-(6): C0 & Cx -> a -> P0 | !Px and C0 & !Cx -> a -> !P0 & Px."""
    return [
        Rule(f"{name}.1", And((c0, cx)), action, Or((p0, Not(px)))),
        Rule(f"{name}.2", And((c0, Not(cx))), action, And((Not(p0), px))),
    ]


def expected_rules() -> dict[str, Rule]:
    forward = "forward"
    white_smaller, white_lower = Atom("white", "<"), Atom("white", "y>")
    red_bigger, red_lower = Atom("red", ">"), Atom("red", "y>")
    rules = [
        Rule("F1", present, forward, white_smaller),
        Rule("F2", present, forward, white_lower),
        Rule("F3", red_present, forward, red_bigger),
        Rule("F4", red_present, forward, red_lower),
    ]
    rules += split("F1.1", present, Atom("red", "<", V1), forward, white_smaller, red_bigger)
    rules += split("F1.2", present, Atom("red", "y<", V2), forward, white_smaller, red_lower)
    rules += [
        # Px = (white, ~); the paper prints !Px = !(white, ~) normalised as (white, %)
        Rule("F3.1.1", And((red_present, present)), forward, Or((red_bigger, Atom("white", "%")))),
        Rule(
            "F3.1.2",
            And((red_present, Not(present))),
            forward,
            And((Not(red_bigger), Atom("white", "~"))),
        ),
        Rule("F3.1.X", red_present, forward, Atom("white", "~"), "abstract"),  # template (11)
        Rule(
            "F2.1.1",
            And((present, Atom("red", "<", V1))),
            forward,
            Or((white_lower, Not(red_bigger))),
        ),
        Rule(
            "F2.1.2",
            And((present, Not(Atom("red", "<", V1)))),
            forward,
            And((Not(white_lower), red_bigger)),
        ),
    ]
    phi = Atom("red", "<", V1)
    for k, cx in enumerate(CAUSES_5B, start=1):  # templates (9)-(10)
        rules.append(
            Rule(
                f"F2.1.1.r{k}", And((present, phi, cx)), forward, Or((white_lower, Not(red_bigger)))
            )
        )
        rules.append(
            Rule(
                f"F2.1.2.r{k}",
                And((present, Not(And((phi, cx))))),
                forward,
                And((Not(white_lower), red_bigger)),
            )
        )
    v5 = Atom("red", "<", 900)  # Fig. 6's Value5: our choice, as in SPEC §2
    white_up = Atom("white", "y<")
    rules.append(
        Rule("F5.1.1", And((present, v5)), "right", Or((white_up, Not(red_bigger))), "rejected")
    )
    rules.append(
        Rule(
            "F5.1.2", And((present, Not(v5))), "right", And((Not(white_up), red_bigger)), "rejected"
        )
    )
    return {r.name: r for r in rules}


def test_rules_sbl_holds_every_rule_printed_in_the_paper() -> None:
    doc = load(PAPER / "rules.sbl")
    assert [r.name for r in doc.rules] == [
        "F1", "F2", "F3", "F4", "F1.1.1", "F1.1.2", "F1.2.1", "F1.2.2", "F3.1.1", "F3.1.2",
        "F3.1.X", "F2.1.1", "F2.1.2",
        *(f"F2.1.{i}.r{k}" for k in range(1, 7) for i in (1, 2)),
        "F5.1.1", "F5.1.2",
    ]  # fmt: skip
    assert set(NAMES) == {r.name for r in doc.rules}


def test_each_paper_rule_is_the_rule_the_templates_give() -> None:
    want = expected_rules()
    got = {r.name: r for r in load(PAPER / "rules.sbl").rules}
    for name in NAMES:
        assert got[name] == want[name], name
        assert got[name].status == want[name].status, name


def test_every_correction_is_noted_in_a_comment() -> None:
    text = (PAPER / "rules.sbl").read_text(encoding="utf-8")
    for slip in ("(Reo»", "(White.-)", "(Red, y<,val ue7)", "(Red, x<,value8)", "(Red, > Value9)",
                 "RIG1 IT", "(RecL< Valuel)", "(Red,</Valuel)", "(Red, <.Value6)", "capitalises"):  # fmt: skip
        assert slip in text, slip
    assert "negation of (White,<) is missing" in text


def scene(
    name: str, red: tuple[int, int, int], white: tuple[int, int, int] | None, rng: int
) -> Scene:
    from sbl_lang.terms import Percept

    ps = [Percept("red", (("size", red[0]), ("x", red[1]), ("y", red[2])))]
    if white is not None:
        ps.append(Percept("white", (("size", white[0]), ("x", white[1]), ("y", white[2]))))
    ps.append(Percept("range", (("value", rng),)))
    return Scene(name, tuple(ps))


def test_scenes_sbl_holds_the_table_of_spec_4() -> None:
    want = [
        scene("s3b", (1000, 80, 30), (6000, 80, 90), 150),
        scene("s3c", (1400, 80, 34), (5000, 80, 96), 150),
        scene("s4a", (2500, 80, 45), (2000, 80, 110), 150),
        scene("s4b", (3500, 80, 52), None, 220),
        scene("s4c", (3500, 80, 52), None, 220),
        scene("s5b", (2000, 60, 40), (3000, 85, 100), 150),
        scene("s5c", (2600, 60, 46), None, 210),
    ]
    got = load(PAPER / "scenes.sbl").scenes
    assert list(got) == [s.name for s in want]
    for s in want:
        assert got[s.name] == s

"""The rules planner (SPEC M11, §3.1): goal regression over abstract rules, details from the
active rules whose conditions hold, greedy search on imagined scenes, oscillation detection.

Two small scripted worlds, written here:

- ``chain``: the goal (green in view) is reached only by two learned transitions: ``turn``
  brings red into view, and ``push`` makes green appear only while red is in view. The
  learner finds the second by a surprise (push with red out of view does nothing), whose
  split abstracts ``(red, %, 0) -> push -> (green, %)``; the planner must regress through it
  to its condition, a subgoal that ``turn`` reaches.
- ``seesaw``: two goals, each undone by the action that reaches the other; a greedy choice
  between them goes back and forth, which the detector reports.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import sbl_lang
from engine import Learner
from engine.agent.life import learner_config_for
from engine.agent.oscillation import OscillationDetector
from engine.agent.planner import Literal, PlanConfig, Planner, needed_transitions, nnf, to_dict
from sbl_lang.printer import format_clause
from sbl_lang.terms import Atom, Goal, Not, Or
from worlds import load_world

CHAIN = """
world chain: scripted, title "two learned transitions to the goal", image (160, 120).
actions: turn, push.
scene s0: white(size=5000, x=80, y=90).
scene s1: red(size=2000, x=80, y=40), white(size=5000, x=80, y=90).
scene s2: red(size=2000, x=80, y=40), green(size=3000, x=80, y=60), white(size=5000, x=80, y=90).
scene s3: red(size=1000, x=80, y=40), green(size=3000, x=80, y=60), white(size=5000, x=80, y=90).
transition s0 -> turn -> s1.
transition s1 -> turn -> s0.
transition s1 -> push -> s2.
transition s2 -> push -> s3.
transition s3 -> turn -> s0.
start: state s0.
state s2: goal.
"""

#: explored by hand: what each learns is spelled out in the test below
EXPLORED = ["turn", "push", "push", "turn", "push", "turn", "push"]

SEESAW = """
world seesaw: scripted, title "two goals, each undone by reaching the other", image (160, 120).
actions: push, pull.
scene r: red(size=8000, x=80, y=40), blue(size=1000, x=80, y=80).
scene b: red(size=1000, x=80, y=40), blue(size=8000, x=80, y=80).
transition r -> pull -> b.
transition b -> push -> r.
start: state r.
"""


def world(tmp_path: Path, text: str):
    path = tmp_path / "w.sbl"
    path.write_text(text, encoding="utf-8")
    return load_world(path)


def goal(text: str) -> Goal:
    return sbl_lang.loads(text).of(Goal)[0]


def learn(w, actions: list[str], config: PlanConfig) -> tuple[Learner, Planner]:
    """The learner's cycle over the explored transitions; the planner lives through them too."""
    learner = Learner(learner_config_for(w))
    planner = Planner(learner, config)
    scene = w.reset(seed=0)
    for a in actions:
        after = w.act(a)
        learner.observe(scene, a, after)
        planner.remember(scene, a, after)
        scene = after
    return learner, planner


def the_rule(learner: Learner, status: str, text: str):
    """The rule of a status written ``condition -> action -> prediction``, whatever its name."""
    found = [r for r in learner.model.rules(status=status)
             if f"{format_clause(r.condition)} -> {r.action} -> {format_clause(r.prediction)}" == text]
    assert len(found) == 1, [f"{r.name}: {r.rule}" for r in learner.model.rules(status=status)]
    return found[0]


GREEN = "goal g: red(size=2000, x=80, y=40), green(size=3000, x=80, y=60), white(size=5000, x=80, y=90)."


@pytest.mark.parametrize("depth", [3, 1])
def test_the_goal_is_reached_by_chaining_two_learned_transitions_through_an_abstract_rule(
        tmp_path: Path, depth: int) -> None:
    w = world(tmp_path, CHAIN)
    learner, planner = learn(w, EXPLORED, PlanConfig(use_places=False, depth=depth))
    link = the_rule(learner, "abstract", "(red, %, 0) -> push -> (green, %)")
    first = the_rule(learner, "active", "(red, ~, 0) -> turn -> (red, %)")
    w.set_state("s0")
    start = w.scene
    g = goal(GREEN)
    needs = needed_transitions(to_dict(start), planner.goal_view(g), planner.features)
    assert needs == [("red", "exists", 1), ("green", "exists", 1)]
    # regression: green needs push through the abstract rule, whose C0 (red in view) is a
    # subgoal that turn reaches; so the chain is turn, push even with a look-ahead of one
    chains = planner.regress(start, needs, w.actions)
    chain = next(c for c in chains if c.actions == ("turn", "push"))
    assert chain.rules == (first.name, link.name) and chain.subgoal == "(red, %, 0)"
    plan = planner.plan(start, g, w.actions)
    assert plan is not None and plan.actions == ("turn", "push"), plan
    assert link.name in plan.links and plan.subgoal == "(red, %, 0)"
    # the details come from active rules whose conditions held in the imagined scenes
    assert plan.active and all(learner.model.rule(n).status == "active" for n in plan.active)
    assert first.name in plan.active
    imagined = [to_dict(s) for s in plan.scenes]
    assert set(imagined[0]) == {"white", "red"} and set(imagined[1]) == {"white", "red", "green"}
    assert plan.distance_now == 2.0 and plan.distance_after == pytest.approx(0.0)
    assert link.name in plan.explain() and "(red, %, 0)" in plan.explain()
    # and in the world the two actions reach the goal
    for a in plan.actions:
        w.act(a)
    assert w.goal and w.state == "s2"


def test_before_the_surprise_the_rule_never_split_is_believed(tmp_path: Path) -> None:
    w = world(tmp_path, CHAIN)
    learner, planner = learn(w, EXPLORED[:3], PlanConfig(use_places=False))  # push never surprised
    assert not learner.model.abstract_rules()
    w.set_state("s0")
    plan = planner.plan(w.scene, goal(GREEN), w.actions)
    # without the abstract rule, regression knows only that push makes green appear (a rule
    # never split); the imagination believes it, and red stays out of view
    assert plan is not None and plan.action == "push" and "turn" not in plan.actions[:1]


def test_a_disjunction_is_believed_by_the_part_that_held_when_its_rule_fired(tmp_path: Path) -> None:
    w = world(tmp_path, CHAIN)
    learner, planner = learn(w, EXPLORED, PlanConfig(use_places=False))
    rule = the_rule(learner, "active", "(red, %, 0) & (green, %, 0) -> push -> (red, <) | (green, ~)")
    # its base (s2 -> s3): red shrank, so (red, <) is what the rule expects
    (lit, belief), = planner.believed(rule)
    assert lit == Literal(Atom("red", "<"), True) and belief > 0.5
    assert nnf(Not(Or((Atom("red", "<"), Not(Atom("green", "~")))))) == \
        sbl_lang.terms.And((Not(Atom("red", "<")), Atom("green", "~")))
    # the imagined push in s2 shrinks red by what the base showed (2000 -> 1000), no more
    w.set_state("s2")
    after, used = planner.imagine(to_dict(w.scene), "push")
    assert after["red"]["size"] == pytest.approx(1000.0) and rule.name in used


def test_oscillation_between_two_goals_is_detected(tmp_path: Path) -> None:
    w = world(tmp_path, SEESAW)
    learner, planner = learn(w, ["pull", "push", "push", "pull", "pull", "push"],
                             PlanConfig(use_places=False))
    goals = [goal("goal g1: red(size=8000, x=80, y=40), blue(size=1000, x=80, y=80)."),
             goal("goal g2: red(size=1000, x=80, y=40), blue(size=8000, x=80, y=80).")]
    detector = OscillationDetector(window=8, repeats=2)
    scene = w.reset(seed=0)
    chosen, events = [], []
    for _ in range(8):
        # greedy: of the goals not achieved here, the one whose plan ends nearest it
        plan = planner.plan_any(scene, goals, w.actions)
        assert plan is not None
        chosen.append(plan.goal)
        ev = detector.observe(plan.goal, plan.action, scene, plan.distance_now, step=w.step)
        if ev is not None:
            events.append(ev)
        scene = w.act(plan.action)
    assert chosen[:4] == ["g2", "g1", "g2", "g1"]
    assert events, chosen
    ev = events[0]
    assert ev["kind"] == "oscillation" and ev["pattern"] == "goals"
    assert sorted(ev["between"]) == ["g1", "g2"] and ev["step"] == 3
    assert "g1" in ev["detail"] and "g2" in ev["detail"]


def test_the_detector_is_quiet_while_the_plans_get_closer() -> None:
    d = OscillationDetector(window=8, repeats=2)
    # alternating goals whose distances keep falling: progress, not an oscillation
    for i, t in enumerate(["a", "b", "a", "b", "a", "b"]):
        assert d.observe(t, "go", f"s{i}", 5.0 - i) is None
    # the same goal from new scenes, closer each time
    for i in range(10):
        assert d.observe("a", "forward", f"t{i}", 3.0 - 0.1 * i) is None


def test_the_detector_reports_planned_actions_that_undo_each_other() -> None:
    d = OscillationDetector(window=8, repeats=2)
    seen = [d.observe("g", a, s, 2.0) for a, s in
            [("left", "x"), ("right", "y"), ("left", "x"), ("right", "y"), ("left", "x")]]
    assert seen[:4] == [None] * 4
    ev = seen[4]
    assert ev is not None and ev["pattern"] == "scenes" and ev["goal"] == "g"
    assert ev["actions"] == ["left", "right", "left", "right", "left"]
    # reported once: the detector starts afresh
    assert d.observe("g", "right", "y", 2.0) is None and d.reported == 1
    # a blocked action that changes nothing, planned again and again, is one too
    d.reset()
    assert [d.observe("g", "backward", "wall", 1.5) for _ in range(3)][-1]["pattern"] == "scenes"


def test_the_agent_logs_the_oscillations_its_detector_sees_without_changing_its_actions() -> None:
    """The agent watches its planned steps (M11): in the grid maze with the rules planner alone
    it meets plans that undo each other and goals that alternate, and logs them; watching is
    pure, so the actions are the same as with a detector that never speaks."""
    from engine.agent import Agent, AgentConfig
    from worlds import load_world

    def run(mute: bool):
        w = load_world("examples/worlds/grid_maze.sbl")
        log: list[dict] = []
        agent = Agent(w, config=AgentConfig(seed=2, plan=PlanConfig(use_places=False)), log=log.append)
        if mute:
            agent.oscillation.observe = lambda *a, **k: None
        agent.run_trials(4)
        return [t.actions for t in agent.trials], log

    actions, log = run(False)
    patterns = {r.get("pattern") for r in log if r["kind"] == "oscillation"}
    assert {"scenes", "goals"} & patterns, patterns
    assert run(True)[0] == actions

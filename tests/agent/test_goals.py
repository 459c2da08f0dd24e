"""The dynamic list of goal scenes (SPEC M11, paper §4.6), by hand-made scenes."""

from __future__ import annotations

import sbl_lang
from engine.agent.goals import GoalList, Similarity, success_ratio
from sbl_lang.terms import Goal

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]

SCENES = sbl_lang.loads(
    """
    scene corner: red(size=4000, x=40, y=50), green(size=3000, x=130, y=50), white(size=8000, x=80, y=100).
    scene corner2: red(size=4200, x=44, y=52), green(size=2900, x=126, y=49), white(size=7900, x=82, y=100).
    scene wall: red(size=9000, x=80, y=60), white(size=5000, x=80, y=100).
    scene far: blue(size=1000, x=80, y=40), white(size=9000, x=80, y=95).
    """
).scenes


def test_a_new_view_is_added_and_a_similar_one_counts_a_success():
    gl = GoalList([])
    ev = gl.on_goal(SCENES["corner"], step=5)
    assert ev.kind == "goal-added" and ev.goal == "g1"
    ev = gl.on_goal(SCENES["corner2"], step=6)  # the same view, a little noise
    assert ev.kind == "goal-success" and ev.goal == "g1"
    assert gl.goals[0].successes == 2
    ev = gl.on_goal(SCENES["wall"], step=7)
    assert ev.kind == "goal-added" and ev.goal == "g2"
    assert [g.name for g in gl.goals] == ["g1", "g2"]


def test_similarity_needs_the_same_objects_and_close_values():
    gl = GoalList([])
    g = Goal("g", SCENES["corner"].percepts)
    assert gl.similar(SCENES["corner2"], g)
    assert not gl.similar(SCENES["wall"], g)  # green missing
    strict = GoalList([], Similarity(xy_abs=2.0))
    assert not strict.similar(SCENES["corner2"], g)  # x differs by 4 pixels


def test_best_ratio_is_tracked_and_failures_lower_it():
    gl = GoalList([Goal("a", SCENES["corner"].percepts, 3, 0), Goal("b", SCENES["wall"].percepts, 1, 0)])
    assert gl.best().name == "a"
    for _ in range(4):
        gl.on_reached_without_goal("a", step=1)
        gl.tried.clear()
    assert success_ratio(gl.get("a")) < success_ratio(gl.get("b"))
    assert gl.best().name == "b"


def test_every_scene_tried_in_vain_means_the_goal_moved():
    gl = GoalList([Goal("a", SCENES["corner"].percepts, 5, 0), Goal("b", SCENES["wall"].percepts, 2, 0)])
    events = gl.on_reached_without_goal("a", step=10)
    assert [e.kind for e in events] == ["goal-failure"] and not gl.moved
    assert gl.best().name == "b"  # a was tried in vain: the next best
    events = gl.on_reached_without_goal("b", step=11)
    assert [e.kind for e in events] == ["goal-failure", "goal-moved"]
    assert gl.moved and gl.best() is None
    # concluding 'moved' leaves no listed scene above a scene found after the move
    assert all(success_ratio(g) <= 0.5 for g in gl.goals)
    gl.on_goal(SCENES["far"], step=30)
    assert not gl.moved
    assert gl.best().name == "g3"


def test_scenes_given_up_and_failed_together_mean_the_goal_moved():
    # SPEC M11: "when every listed scene has been tried without the goal signal, conclude
    # the goal moved": a scene given up counts as tried, so the last one failing concludes it
    gl = GoalList([Goal("a", SCENES["corner"].percepts, 5, 0), Goal("b", SCENES["wall"].percepts, 2, 0)])
    assert gl.give_up("a", step=10) == [] and not gl.moved
    events = gl.on_reached_without_goal("b", step=11)
    assert [e.kind for e in events] == ["goal-failure", "goal-moved"]
    assert gl.moved and gl.best() is None
    # and the other way round: the last one given up after a failure
    gl = GoalList([Goal("a", SCENES["corner"].percepts, 5, 0), Goal("b", SCENES["wall"].percepts, 2, 0)])
    assert [e.kind for e in gl.on_reached_without_goal("a", step=10)] == ["goal-failure"]
    assert [e.kind for e in gl.give_up("b", step=11)] == ["goal-moved"]


def _moved_then_found_elsewhere(forget: bool) -> GoalList:
    """Scenes a and b tried in vain (the goal moved), then the goal found at a new view."""
    gl = GoalList([Goal("a", SCENES["corner"].percepts, 5, 0), Goal("b", SCENES["wall"].percepts, 2, 0)],
                  forget_moved=forget)
    gl.on_reached_without_goal("a", step=10)
    gl.on_reached_without_goal("b", step=11)
    assert gl.moved
    assert gl.on_goal(SCENES["far"], step=30).goal == "g3"
    return gl


def test_scenes_listed_when_the_goal_moved_are_forgotten_for_tracking_with_the_option():
    """After a second move only the scene found since the first is tried: one failure of it
    concludes "moved" again (without the option a and b must be tried once more first)."""
    gl = _moved_then_found_elsewhere(forget=True)
    assert gl.best().name == "g3"
    gl.tried.clear()  # a new trial
    events = gl.on_reached_without_goal("g3", step=40)
    assert [e.kind for e in events] == ["goal-failure", "goal-moved"]
    assert gl.best() is None

    gl = _moved_then_found_elsewhere(forget=False)
    gl.tried.clear()
    assert [e.kind for e in gl.on_reached_without_goal("g3", step=40)] == ["goal-failure"]
    assert not gl.moved and gl.best().name in ("a", "b")


def test_a_forgotten_scene_met_on_the_goal_again_is_tracked_again():
    gl = _moved_then_found_elsewhere(forget=True)
    assert gl.forgotten("a") and gl.forgotten("b")
    assert gl.on_goal(SCENES["corner2"], step=31).kind == "goal-success"  # a's view, on the goal
    assert not gl.forgotten("a") and gl.forgotten("b")
    gl.tried.add("g3")
    assert gl.best().name == "a"


def test_goal_scenes_are_kept_in_the_learners_model_and_saved():
    from engine import Learner

    learner = Learner()
    gl = GoalList(learner.model.goals)
    gl.on_goal(SCENES["corner"], step=1)
    gl.on_goal(SCENES["corner2"], step=2)
    text = learner.dumps()
    again = Learner.loads(text)
    assert again.model.goals == learner.model.goals
    assert again.model.goals[0].successes == 2


def test_a_goal_given_before_learning_is_planned_to_and_reported_reached():
    # SPEC M11: goals can be given before learning, as goal statements; the agent
    # explores until a plan exists, then plans there (not by chance: the action is planned)
    from engine import Learner
    from engine.agent import Agent, AgentConfig
    from engine.agent.life import learner_config_for
    from worlds import load_world

    world = load_world("examples/worlds/walkthrough.sbl")
    learner = Learner(learner_config_for(world))
    for goal in sbl_lang.load("examples/goals/walkthrough.sbl").of(Goal):
        learner.add(goal)
    log: list[dict] = []
    agent = Agent(world, learner, AgentConfig(seed=3), log=log.append)
    agent.run_steps(60)
    reached = [i for i, r in enumerate(log) if r["kind"] == "goal-reached"]
    assert reached, [r["kind"] for r in log]
    assert all(log[i]["goal"] == "at_the_wall" for i in reached)
    last_action = [r for r in log[: reached[0]] if r["kind"] == "action"][-1]
    assert last_action["planned"] and last_action["via"] in ("places", "rules")


def test_track_nearest_tracks_the_goal_view_nearest_the_scene_now():
    # snapshot homing (SPEC §3.1, non-normative): of the untried goal scenes, the one whose view
    # matches where the agent looks, not the best success ratio alone; a scene that failed more
    # often than it was met on the goal is left out
    from engine.agent import Agent, AgentConfig
    from worlds import load_world

    def agent(nearest: bool) -> Agent:
        world = load_world(str(ROOT / "examples" / "worlds" / "grid_maze.sbl"))
        a = Agent(world, config=AgentConfig(seed=1, track_nearest=nearest))
        a.start()
        for _ in range(150):  # the features that change under actions are learned first
            a.cycle(explore_only=True)
        here = a.scene.percepts
        far = SCENES["far"].percepts
        a.goals.goals[:] = [Goal("g1", far, 5, 0), Goal("g2", here, 1, 0), Goal("g3", here, 1, 3)]
        return a

    assert agent(False)._target().name == "g1"  # the best success ratio
    a = agent(True)
    assert a._target().name == "g2"
    a.goals.current = None
    a.goals.tried.add("g2")
    assert a._target().name == "g1"  # g3, as near, failed more often than it was met

"""The commands that act: a world to live in, steps and runs of the life cycle, faults,
camera pictures, and plans towards a goal scene.

They go through :class:`engine.agent.Agent` (one whole cycle per step: choose
or take the given action, predict, act, observe) and the world's public
interface; the engine core never sees the world.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sbl_lang.errors import SblError
from sbl_lang.printer import format_percepts
from sbl_lang.terms import Goal, Scene

from ..experiments import stop_on_ctrl_c
from . import words as W
from .args import CommandError, Word, did_you_mean
from .model_commands import action_arg, scene_arg, summary
from .registry import arity, command

if TYPE_CHECKING:  # pragma: no cover
    from .session import Call, Session


def load_world(spec: str | None) -> Any:
    """A world from a file, or the built-in water maze arena for ``None`` / ``arena``."""
    from pathlib import Path

    from worlds import load_world as load

    if spec is None or (spec in ("arena", "water_maze") and not Path(spec).exists()):
        return load(None)
    return load(spec)


def _scene_text(scene: Scene | None) -> str:
    return "{" + format_percepts(scene.percepts) + "}" if scene is not None else "{}"


def _flush_notes(session: Session) -> list[str]:
    out = []
    for rec in session.notes:
        kind = rec.get("kind")
        if kind == "world":
            out.append(f"  world     {rec.get('event')}")
        elif kind == "oscillation":
            out.append(f"  oscillation tracking {rec.get('goal')}: {rec.get('detail')}")
        elif kind in ("trial-start", "trial-end"):
            continue
        else:
            detail = rec.get("detail") or ""
            out.append(f"  {kind:<9} {rec.get('goal') or ''} {detail}".rstrip())
    session.notes.clear()
    return out


@command("world", ":world [FILE]", "live in a world: an arena script or a scripted world",
         "Load a world (a file in the language with a 'world' record; without FILE, or 'arena', "
         "the built-in water maze) and reset it with the session's seed. The agent keeps this "
         "session's model. Then :step, :run, :fault, :camera and :plan act in it.",
         ":world examples/worlds/walkthrough.sbl", args=("file",))
def _world(session: Session, call: Call) -> None:
    args = arity(call, 0, 1, ":world [FILE]")
    world = load_world(args[0].text if args else None)
    session.attach(world)
    session.say(f"world {world.name}: {world.describe_state()}; actions "
                f"{', '.join(world.actions)}")


@command("step", ":step [ACTION]", "one whole cycle in the world",
         "Choose an action (planned towards the tracked goal scene, else exploratory) or take "
         "ACTION, then predict, act, observe: detect surprises, analyse, adapt. Prints the step, "
         "the action, the scene after it and every event (rules created, surprised, split, "
         "refined, rejected, relevance changes, goal scenes).", ":step forward",
         args=("action",), world=True)
def _step(session: Session, call: Call) -> None:
    args = arity(call, 0, 1, ":step [ACTION]")
    action = None
    if args:
        action = args[0].text
        if action not in session.world.actions:
            raise CommandError(f"the world offers no action '{action}'"
                               f"{did_you_mean(action, session.world.actions)} (actions: "
                               f"{', '.join(session.world.actions)})", args[0].column)
    try:
        rec = session.agent.cycle(action=action)
    except (ValueError, RuntimeError) as e:
        raise CommandError(str(e), args[0].column if args else call.column) from None
    how = "given" if action else ("planned" if rec.planned else "explored")
    target = f" towards {rec.target}" if rec.target and rec.planned else ""
    model_step = session.learner.step
    clock = f"trial {rec.trial}" + (f", model step {model_step}" if model_step != rec.step else "")
    session.say(f"step {rec.step} ({clock}): {rec.action} ({how}{target}); world now "
                f"{session.world.describe_state()}{'; on the goal' if rec.goal else ''}")
    session.say(f"  scene     {_scene_text(session.agent.scene)}")
    for e in rec.events:
        session.say(f"  {e.describe()}")
    for line in _flush_notes(session):
        session.say(line)


@command("run", ":run N", "N cycles of the life cycle (trials end on the goal)",
         "Run N actions of the life cycle: planned or exploratory actions, learning from every "
         "one; reaching the hidden goal ends the trial (after the 10 random actions that gather "
         "goal scenes) and starts the next. One line per step, then a summary. Ctrl-C stops the "
         "run; what was learned stays.", ":run 50", args=(), world=True)
def _run(session: Session, call: Call) -> None:
    (word,) = arity(call, 1, 1, ":run N")
    try:
        n = int(word.text)
    except ValueError:
        raise CommandError(f"expected a whole number of steps, not '{word.text}'",
                           word.column) from None
    if n < 1:
        raise CommandError(f"the number of steps must be at least 1, not {n}", word.column)
    agent = session.agent
    done = [0, 0]  # steps, surprises

    def progress(rec: Any) -> None:
        done[0] += 1
        done[1] += rec.surprises
        how = "planned" if rec.planned else "explored"
        made = sum(1 for e in rec.events if e.kind in ("created", "split", "refined"))
        gone = sum(1 for e in rec.events if e.kind == "rejected")
        bits = [f"{W.plural(rec.surprises, 'surprise')}"]
        if made:
            bits.append(f"{made} new")
        if gone:
            bits.append(f"{gone} rejected")
        if rec.goal:
            bits.append("on the goal")
        session.say(f"step {rec.step:<4} {rec.action:<10} {how:<8} {', '.join(bits)}")
        for line in _flush_notes(session):
            session.say(line)
        if stop_asked():  # Ctrl-C is honoured between cycles, never inside one
            raise _Stopped

    start = session.world.step
    interrupted = False
    with stop_on_ctrl_c() as stop_asked:
        try:
            agent.run_steps(n, progress)
        except _Stopped:
            interrupted = True
        except (ValueError, RuntimeError) as e:
            raise CommandError(f"the run stopped after {done[0]} steps: {e}",
                               call.column) from None
    taken = session.world.step - start
    head = "interrupted after" if interrupted else "ran"
    session.say(f"{head} {W.plural(taken, 'step')}: {W.plural(done[1], 'surprise')}; model at "
                f"{summary(session.learner)}; world now {session.world.describe_state()}")


class _Stopped(Exception):
    """Ctrl-C during :run, raised between two cycles."""


@command("fault", ":fault EVENT", "inject a fault or change into the world now",
         "EVENT is the words of a world event, as after 'at step N:' in a script: flip camera, "
         "swap left right, add action A, remove action A, add sensor NAME constant V, add sensor "
         "NAME random LO HI, remove sensor NAME, drop sensor NAME for N, move platform to (X, Y), "
         "move robot to (X, Y, HEADING) or, in a scripted world, move robot to STATE. It takes "
         "effect now; the next step sees it.", ":fault flip camera", args=("event",), world=True)
def _fault(session: Session, call: Call) -> None:
    from worlds.events import EventError, MoveRobot, locate, parse
    from worlds.events import command as event_command

    text = call.rest
    col = call.rest_column
    if not text:
        raise CommandError("missing the event: usage :fault EVENT (e.g. :fault flip camera)",
                           call.end_column())
    world = session.world
    prefix = len(f"at step {int(world.step)}: ")  # how worlds.events.command writes the event

    def column(span_column: int) -> int:
        return col + max(span_column - 1 - prefix, 0)

    try:
        event = event_command(text, at=world.step)
    except SblError as e:
        raise CommandError(e.first.message, column(e.first.column)) from None
    except EventError as e:
        raise CommandError(e.message, col) from None
    try:
        world.apply(event)
        fault = parse(event)
    except EventError as e:
        span = getattr(locate(event, e), "span", None)
        raise CommandError(e.message, column(span.column) if span is not None else col) from None
    except ValueError as e:
        raise CommandError(str(e), col) from None
    session.say(f"applied at step {world.step}: {text.rstrip('.')}")
    if isinstance(fault, MoveRobot):
        # the robot was carried: look again, so the next step starts from where it is now
        scene = _look_again(world)
        if scene is not None:
            session.agent.scene = scene
            session.say(f"  world now {world.describe_state()}")
            session.say(f"  scene     {_scene_text(scene)}")


def _look_again(world: Any) -> Scene | None:
    if hasattr(world, "set_state"):
        return world.set_state(world.describe_state())
    if hasattr(world, "set_pose") and hasattr(world, "pose"):
        return world.set_pose(world.pose)
    return None


@command("camera", ":camera FILE.png [overhead]", "write what the robot's camera sees as PNG",
         "The image the camera saw last (the arena's first-person view, 160 x 120 by default), or "
         "with 'overhead' the arena from above with the walls, the hidden platform and the "
         "trajectory. Scripted worlds have no pictures.", ":camera cam.png",
         args=("file", "render"), world=True)
def _camera(session: Session, call: Call) -> None:
    import cv2

    from sbl_lang.files import write_bytes_atomic

    args = arity(call, 1, 2, ":camera FILE.png [overhead]")
    mode = "camera"
    if len(args) == 2:
        if args[1].text not in ("camera", "overhead"):
            raise CommandError(f"expected 'overhead' (or 'camera'), not '{args[1].text}'",
                               args[1].column)
        mode = args[1].text
    world = session.world
    modes = tuple(getattr(world, "render_modes", ()))
    if mode not in modes:
        raise CommandError(f"the world '{world.name}' has no {mode} picture (a scripted world has "
                           "none)" if not modes else f"the world has no '{mode}' picture (it has "
                           f"{', '.join(modes)})", call.column)
    path = args[0]
    if not path.text.lower().endswith(".png"):
        raise CommandError(f"the file must end in .png, not '{path.text}'", path.column)
    img = world.render(mode)
    ok, data = cv2.imencode(".png", img[:, :, ::-1])
    if not ok:  # pragma: no cover - opencv failing to encode a uint8 RGB image
        raise CommandError("the picture could not be encoded as PNG", path.column)
    try:
        write_bytes_atomic(path.text, data.tobytes())
    except OSError as e:
        raise CommandError(f"cannot write '{path.text}': {e.strerror or e}", path.column) from None
    session.say(f"wrote {path.text}: the {mode} view, {img.shape[1]} x {img.shape[0]}")


@command("plan", ":plan [GOAL] [from SCENE]", "plan towards a goal scene with the learned rules",
         "Plan from the scene the robot sees now (or from SCENE, a stored or inline scene) to "
         "the goal scene GOAL (a goal of the model, or a scene written inline like "
         "{red(size=3500)}; without it, the best goal) by goal regression over the abstract rules, "
         "the details imagined from the active rules whose conditions hold, with a greedy "
         "look-ahead (M11). Prints the actions and the goal distance now and after them, the "
         "scene imagined after each action, and the rules used by name; or says that no plan "
         "brings the goal closer.",
         ":plan g1 from s3b", args=("goal", "option", "scene"))
def _plan(session: Session, call: Call) -> None:
    from ..agent import Planner
    from ..agent.goals import GoalList

    args = arity(call, 0, 3, ":plan [GOAL] [from SCENE]")
    L = session.learner
    goal_word: Word | None = None
    scene: Scene | None = None
    where = "the scene seen now"
    rest = list(args)
    if rest and rest[0].text != "from":
        goal_word = rest.pop(0)
    if rest:
        if rest[0].text != "from" or len(rest) != 2:
            raise CommandError("expected 'from SCENE' after the goal", rest[0].column)
        scene = scene_arg(session, call, rest[1])
        where = scene.name or "this scene"
    elif session.agent is not None:
        scene = session.agent.scene
    if scene is None:
        raise CommandError("no world to plan from: give a scene, e.g. :plan g1 from s3b",
                           call.end_column())
    goals = L.model.goals
    gl = session.agent.goals if session.agent is not None else GoalList(goals)
    goal: Goal | Scene | None
    if goal_word is not None and goal_word.text.startswith("{"):
        goal = scene_arg(session, call, goal_word)
        goal_name = "the goal " + _scene_text(goal)
    elif goal_word is not None:
        goal = gl.get(goal_word.text)
        if goal is None:
            names = [g.name for g in goals]
            have = ", ".join(names) or "none; add one with goal NAME: ... ."
            raise CommandError(f"unknown goal '{goal_word.text}'"
                               f"{did_you_mean(goal_word.text, names)} (goals: {have})",
                               goal_word.column)
        goal_name = goal.name
    else:
        goal = gl.best() or (goals[0] if goals else None)
        if goal is None:
            raise CommandError("no goal scene to plan to: add one, e.g. goal g1: red(size=3000).",
                               call.column)
        goal_name = goal.name
    planner = session.agent.planner if session.agent is not None else Planner(L)
    actions = session.actions()
    plan = planner.plan(scene, goal, actions)
    if plan is None:
        session.say(f"No plan brings {goal_name} closer from {where} (with {', '.join(actions)}).")
        return
    session.say(f"Plan to {goal_name} from {where}: {', '.join(plan.actions)}; goal distance "
                f"{plan.distance_now:.3f} -> {plan.distance_after:.3f}. The next action is "
                f"{plan.action}.")
    if plan.subgoal == "places":
        session.say("  on the place graph (the places learned from experience); no rules used")
        return
    for k, imagined in enumerate(plan.scenes, 1):
        session.say(f"  imagined after {', '.join(plan.actions[:k])}: "
                    f"{format_percepts(imagined.percepts)}")
    model = L.model
    abstract = [n for n in plan.links if n in model and model.rule(n).status == "abstract"]
    general = [n for n in plan.links if n not in abstract]
    links = []
    if abstract:
        links.append(", ".join(abstract) + " (abstract)")
    if general:
        links.append(", ".join(general) + " (never split)")
    if links:
        session.say("  regression over: " + "; ".join(links))
    if plan.subgoal:
        session.say(f"  subgoal first: {plan.subgoal}")
    if plan.active:
        session.say("  details from: " + ", ".join(plan.active)
                    + " (the active rules whose predictions made the imagined scenes)")


@command("scene", ":scene", "the scene the robot sees now, as a scene statement",
         "Print the scene the world's robot perceives now as a 'scene now: ... .' statement, so "
         "that it can be stored (paste it) and used with :predict and :plan.", ":scene",
         world=True)
def _scene(session: Session, call: Call) -> None:
    arity(call, 0, 0, ":scene")
    scene = session.agent.scene
    body = format_percepts(scene.percepts) if scene is not None else ""
    session.say(f"scene now: {body}." if body else "scene now: .")
    session.say(f"# world {session.world.name}: {session.world.describe_state()}, step "
                f"{session.world.step}, trial {session.world.trial}")


@command("goal", ":goal NAME", "record the scene the robot sees now as a goal scene",
         "Add the world's current scene to the goal scenes as NAME (or replace the goal of that "
         "name), with no successes or failures: a goal given on request, during learning. The "
         "agent tracks it like any goal scene; reaching it by plan is reported as goal-reached.",
         ":goal corner", world=True)
def _goal(session: Session, call: Call) -> None:
    import re

    (name,) = arity(call, 1, 1, ":goal NAME")
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z0-9_]+)*", name.text):
        raise CommandError(f"'{name.text}' is not a name (letters, digits, '_' and '.', "
                           "starting with a letter)", name.column)
    scene = session.agent.scene
    if scene is None:
        raise CommandError("the world has no scene yet: take a :step first", call.column)
    goal = Goal(name.text, scene.percepts, 0, 0)
    replaced = any(g.name == name.text for g in session.learner.model.goals)
    session.learner.add(goal)
    session.say(f"{'replaced' if replaced else 'added'}     goal {name.text}: "
                f"{format_percepts(scene.percepts)}")


__all__ = ["action_arg", "load_world"]

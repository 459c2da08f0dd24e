"""The commands about the model: help, load, save, rules, show, explain, why, predict,
relevance, goals, graph, quit.

What they print is in the language where it can be (``:show`` prints the
rule and its scenes as statements, ``:goals`` prints goal statements), with
``#`` comments for what is not, so output can be pasted back into a file.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

import sbl_lang
from sbl_lang.errors import SblError
from sbl_lang.printer import format_percepts, show, show_clause
from sbl_lang.terms import Scene

from ..model import STATUSES
from . import lineage as LG
from . import words as W
from .args import CommandError, Word, did_you_mean, options
from .registry import COMMANDS, arity, command, lookup

if TYPE_CHECKING:  # pragma: no cover
    from ..learner import Learner
    from .session import Call, Session


# ---------------------------------------------------------------------------
# shared helpers


def rule_name(session: Session, word: Word) -> str:
    """A rule name the lineage knows, or an error at the word with close names."""
    model = session.learner.model
    if word.text in model.lineage:
        return word.text
    close = LG.close_names(model, word.text)
    hint = f"; did you mean {', '.join(close)}?" if close else ""
    raise CommandError(f"unknown rule '{word.text}'{hint}", word.column)


def summary(learner: Learner) -> str:
    counts = Counter(r.status for r in learner.model)
    parts = ", ".join(f"{counts[s]} {s}" for s in STATUSES if counts[s])
    n = len(learner.model)
    return f"step {learner.step}, {W.plural(n, 'rule')}" + (f" ({parts})" if parts else "")


def scene_arg(session: Session, call: Call, word: Word) -> Scene:
    """A scene by name (stored in the model) or inline: ``{red(size=1), white}``."""
    text = word.text
    if text.startswith("{"):
        inner = text[1:-1]
        head = "scene _: "
        try:
            doc = sbl_lang.loads(head + inner + ".", session.source)
        except SblError as e:
            d = e.first
            col = word.column + 1 + max(d.column - 1 - len(head), 0)
            raise CommandError(d.message, col) from None
        sc = doc.scenes["_"]
        return Scene(None, sc.percepts)
    scenes = session.learner.model.scenes
    if text in scenes:
        return scenes[text]
    raise CommandError(f"unknown scene '{text}'{did_you_mean(text, scenes)} (a scene stored in the "
                       "model, or an inline scene such as {red(size=1000), white})", word.column)


def action_arg(session: Session, word: Word) -> str:
    known = session.actions()
    if word.text in known:
        return word.text
    have = ", ".join(known) or "none yet"
    raise CommandError(f"unknown action '{word.text}'{did_you_mean(word.text, known)} (known: "
                       f"{have})", word.column)


# ---------------------------------------------------------------------------
# the commands


@command("help", ":help [COMMAND]", "list the commands, or explain one",
         "Without an argument, list every command with a line about it, and how statements are "
         "typed. With a command name (with or without its ':'), its usage, what it does and an "
         "example.", ":help explain", args=("command",), aliases=("h", "?"))
def _help(session: Session, call: Call) -> None:
    args = arity(call, 0, 1, ":help [COMMAND]")
    if args:
        name = args[0].text.lstrip(":")
        cmd = lookup(name)
        if cmd is None:
            raise CommandError(f"unknown command ':{name}'"
                               f"{did_you_mean(':' + name, [':' + n for n in COMMANDS])}",
                               args[0].column)
        session.say(f"usage: {cmd.usage}")
        session.say(W.wrap(cmd.help, session.width or 100, "  ", "  "))
        if cmd.world:
            session.say("  (needs a world: sbl repl --world WORLD)")
        if cmd.aliases:
            session.say("  also: " + ", ".join(":" + a for a in cmd.aliases))
        if cmd.example:
            session.say(f"  example: {cmd.example}")
        return
    session.say("Commands (':help COMMAND' tells more):")
    width = max(len(c.usage) for c in COMMANDS.values())
    for c in COMMANDS.values():
        session.say(f"  {c.usage:<{width}}  {c.summary}")
    session.say("Any other line is a statement of the language, put into the model:")
    session.say("  rule NAME: CONDITION -> ACTION -> PREDICTION.    advice WEIGHT NAME: ... .")
    session.say("  scene NAME: OBJECT(attr=N, ...), ... .          goal NAME: OBJECT(...), ... .")
    session.say("  example NAME: SCENE -> ACTION -> SCENE ... .     (the learner observes it)")
    session.say("A statement may span lines: input goes on until its closing '.'.")


@command("load", ":load FILE", "load a saved model, or add the statements of a file",
         "A saved model (a file that starts with a 'model:' record, as :save and 'sbl replay "
         "--save' write) replaces the model in the session. Any other file in the language has "
         "its statements added, in order, as if typed: rules, advice, scenes, goals, tolerances, "
         "and examples of recorded scenes, which are replayed (quietly: 'sbl replay' shows every "
         "event). It is all or nothing: if one statement cannot be taken, none is.",
         ":load examples/paper/walkthrough.sbl",
         args=("file",))
def _load(session: Session, call: Call) -> None:
    from ..learner import Learner
    from .statements import put, tally

    (word,) = arity(call, 1, 1, ":load FILE")
    path = word.text
    text = sbl_lang.read_source(path)
    doc = sbl_lang.loads(text, path)
    if doc.records("model"):
        learner = Learner.loads(text, path)
        session.install(learner)
        session.mark_saved()
        session.say(f"loaded {path}: a saved model, {summary(learner)}")
        return
    if put(session, doc.statements, 1, source=path, quiet=True):
        session.say(f"loaded {path}: {tally(doc.statements)}; model now at "
                    f"{summary(session.learner)}")


@command("save", ":save FILE", "save the model (atomically)",
         "Write the whole model (rules of every status, lineage, relevance, goals, tolerances, "
         "counts) as text in the language to FILE, through a temporary file and a rename, so a "
         "failure never leaves half a file. ':load FILE' or 'sbl repl FILE' reads it back.",
         ":save m.sbl", args=("file",))
def _save(session: Session, call: Call) -> None:
    (word,) = arity(call, 1, 1, ":save FILE")
    try:
        session.learner.save(word.text)
    except OSError as e:
        raise CommandError(f"cannot write '{word.text}': {e.strerror or e}", word.column) from None
    session.mark_saved()
    session.say(f"saved {word.text}: {summary(session.learner)}")


@command("rules", ":rules [action=A] [feature=F] [status=S]", "a table of the rules",
         "One line per rule, in the order the rules were made: name, status, how often it fired "
         "and failed, and the rule. Filters narrow it: action=forward, feature=white.size, "
         "status=active (or trace, rejected, abstract, advice, purged, all).",
         ":rules action=forward status=active", args=("filter", "filter", "filter"),
         filters=("action", "feature", "status"))
def _rules(session: Session, call: Call) -> None:
    opts = options(call.args, ("action", "feature", "status"))
    model = session.learner.model
    status = opts["status"].text if "status" in opts else None
    if status == "all":
        status = None
    elif status is not None and status not in STATUSES + ("purged",):
        w = opts["status"]
        raise CommandError(f"unknown status '{status}'"
                           f"{did_you_mean(status, STATUSES + ('purged',))} (statuses: "
                           f"{', '.join(STATUSES)}, purged, all)", w.column)
    action = opts["action"].text if "action" in opts else None
    if action is not None:
        action_arg(session, opts["action"])
    feature = opts["feature"].text if "feature" in opts else None
    if feature is not None:
        known = {r.feature for r in model} | set(model.relevance.seen)
        if feature not in known:
            w = opts["feature"]
            raise CommandError(f"unknown feature '{feature}'{did_you_mean(feature, sorted(known))}"
                               " (features are object.attribute, e.g. white.size)", w.column)
    rows = []
    if status != "purged":
        for r in model.rules(status, action, feature):
            st = r.status if r.weight is None else f"advice {r.weight}"
            rows.append((r.name, st, str(r.fired), str(r.failed), _rule_text(r.rule)))
    if status in (None, "purged"):
        for n in LG.names(model):
            if n in model:
                continue
            ri = LG.info(model, n)
            if (action and ri.rule.action != action) or feature:  # purged nodes keep no feature
                continue
            rows.append((n, "purged", "-", "-", _rule_text(ri.rule)))
    if not rows:
        given = " ".join(f"{k}={v.text}" for k, v in opts.items())
        session.say(f"no rules{' with ' + given if given else ''}")
        return
    wn = max(len("name"), *(len(r[0]) for r in rows))
    ws = max(len("status"), *(len(r[1]) for r in rows))
    lines = [f"{'name':<{wn}}  {'status':<{ws}}  fired  failed  rule"]
    for name, st, fired, failed, text in rows:
        lines.append(f"{name:<{wn}}  {st:<{ws}}  {fired:>5}  {failed:>6}  {text}")
    counts = Counter(r[1].split()[0] for r in rows)
    lines.append(f"{W.plural(len(rows), 'rule')}: "
                 + ", ".join(f"{v} {k}" for k, v in counts.items()))
    session.page(lines)  # a screen at a time at a terminal, plain when piped


@command("show", ":show RULE", "a rule, its status, sibling, base and surprise scenes",
         "The rule as a statement of the language, then '#' comments with its status, where it "
         "came from, its counts, its feature and stem, its sibling and abstract rule, and its base "
         "scenes (base-condition and base-consequence) and last surprised scenes, printed as "
         "scene statements: the output is itself valid text in the language.", ":show F1.1.1",
         args=("rule",))
def _show(session: Session, call: Call) -> None:
    (word,) = arity(call, 1, 1, ":show RULE")
    name = rule_name(session, word)
    model = session.learner.model
    ri = LG.info(model, name)
    st = ri.state
    if st is not None:
        session.say(show(st.statement()))
    else:
        session.say("% purged from the model; as it was:")
        session.say(show(ri.rule))
    fate = ri.fate or {}
    line = f"# status {ri.status}"
    if ri.status == "purged":
        p = ri.purged or {}
        line += f" at step {p.get('step', '?')} ({p.get('reason', '')}; it was {p.get('was', '?')})"
    elif fate:
        line += f" since step {fate.get('step', '?')} ({fate.get('reason', '')}" + (
            f": {fate['detail']})" if fate.get("detail") else ")")
    line += f"; born at step {ri.born} ({ri.origin})"
    if st is not None:
        line += f"; fired {st.fired}, failed {st.failed}"
    session.say(line)
    facts = []
    if st is not None:
        facts.append(f"feature {st.feature}")
        facts.append(f"stem {show_clause(st.stem)}")
        if st.weight:
            facts.append(f"weight {st.weight}")
    sib = LG.sibling(model, name)
    facts.append(f"sibling {sib}" if sib else "no sibling (never split)")
    ab = LG.abstract_of(model, name)
    if ab and ab != name:
        facts.append(f"abstract rule {ab}")
    session.say("# " + "; ".join(facts))
    if st is not None and st.pair is not None:
        p = st.pair
        session.say(f"# pair: cause {show_clause(p.cause)}, Px {show_clause(p.px)}, "
                    f"p0 {show_clause(p.p0)}")
    shown: set[str] = set()
    base = st.base if st is not None else ri.scenes
    _scenes(session, "base scenes (base-condition-scene -> base-consequence-scene)", base, shown)
    surprise = st.surprise if st is not None else None
    _scenes(session, "last surprise (surprised-condition-scene -> surprised-consequence-scene)",
            surprise, shown)


def _scenes(session: Session, title: str, names: tuple[str, str] | None, shown: set[str]) -> None:
    if not names:
        session.say(f"# {title.split(' (')[0]}: none")
        return
    session.say(f"# {title}: {names[0]} -> {names[1]}")
    scenes = session.learner.model.scenes
    for n in names:
        if n in shown or n not in scenes:
            continue
        shown.add(n)
        session.say(show(scenes[n]))


@command("explain", ":explain RULE", "why a rule exists, in words (its lineage)",
         "Walk the lineage graph from the rule's first ancestor down to it: when it was created, "
         "from which scenes and which change; each split or refinement, with the surprise (what "
         "was predicted, what was observed), the scenes compared and the cause; its sibling and "
         "abstract rule; whether and why it was rejected or purged; its descendants. 'sbl explain "
         "MODEL RULE' prints the same.", ":explain F1.1.1", args=("rule",))
def _explain(session: Session, call: Call) -> None:
    from .explain import explain

    (word,) = arity(call, 1, 1, ":explain RULE")
    session.say(explain(session.learner.model, rule_name(session, word), session.width))


@command("why", ":why [all]", "the last surprise: rules, predictions, what happened, causes",
         "The last cycle in which a prediction failed: the action and scenes, each surprised rule "
         "with what it predicted and what was observed, the causes the analysis found (and of "
         "which tier), and what came of it (split, refined, rejected, nothing learned). A big "
         "model can surprise hundreds of rules at once: the first 12 are told, ':why all' tells "
         "every one.", ":why", args=("all",))
def _why(session: Session, call: Call) -> None:
    from .why import why

    args = arity(call, 0, 1, ":why [all]")
    if args and args[0].text != "all":
        raise CommandError(f"expected 'all' or nothing, not '{args[0].text}'", args[0].column)
    session.say(why(session.learner, session.width, None if args else 12))


@command("predict", ":predict [SCENE] ACTION", "the rules that fire and what they predict",
         "SCENE is a scene stored in the model (by name) or an inline one in braces, "
         "{red(size=1000), white}; with a world it may be left out (the scene the robot sees "
         "now). Lists the active and advice rules of ACTION whose condition holds, each with its "
         "prediction in the language and in words, then the abstract rules that hold (used by the "
         "planner only).", ":predict {white(size=3000), red(size=2000)} forward",
         args=("scene", "action"))
def _predict(session: Session, call: Call) -> None:
    args = arity(call, 1, 2, ":predict [SCENE] ACTION")
    L = session.learner
    if len(args) == 1:
        if session.agent is None or session.agent.scene is None:
            raise CommandError("give a scene (a name or {...}): there is no world to look at",
                               args[0].column)
        scene, where = session.agent.scene, "the scene seen now"
    else:
        scene = scene_arg(session, call, args[0])
        where = scene.name or "this scene"
    action = action_arg(session, args[-1])
    fired = L.predict(scene, action)
    known = L.model.relevance.seen
    if not fired:
        session.say(f"In {where}, no rule predicts anything for {action}.")
    else:
        session.say(f"In {where}, {action} fires {W.plural(len(fired), 'rule')}:")
        wn = max(len(r.name) for r in fired)
        for r in fired:
            tag = f" (advice {r.weight})" if r.weight else ""
            session.say(f"  {r.name:<{wn}}  predicts {show_clause(r.prediction)}{tag}: "
                        f"{W.clause(r.prediction, tense='present', known=known)}")
    ab = [r for r in L.model.abstract_rules(action) if L.holds(r.condition, scene)]
    if ab:
        session.say("Abstract rules that hold (for the planner): " +
                    ", ".join(f"{r.name} -> {show_clause(r.prediction)}" for r in ab))


@command("relevance", ":relevance [action=A]", "which features are used for which action",
         "The feature-relevance table (M8): features that never changed (constant, used for no "
         "action), features flagged irrelevant to an action and why, features forced relevant "
         "again, and the runs of failing cycles that count towards a flag.", ":relevance "
         "action=left", args=("filter",), filters=("action",))
def _relevance(session: Session, call: Call) -> None:
    opts = options(call.args, ("action",))
    action = action_arg(session, opts["action"]) if "action" in opts else None
    table = session.learner.model.relevance
    rows = []
    for f, a, state, reason in table.flags(action):
        fl = table.flag(f, a) if a != "*" else None
        rows.append((f, a, state, str(fl.step) if fl else "-", reason))
    if not rows:
        session.say("every feature seen is relevant to " + (action or "every action"))
    else:
        wf = max(len("feature"), *(len(r[0]) for r in rows))
        wa = max(len("action"), *(len(r[1]) for r in rows))
        ws = max(len("state"), *(len(r[2]) for r in rows))
        session.say(f"{'feature':<{wf}}  {'action':<{wa}}  {'state':<{ws}}  step  reason")
        for f, a, state, step, reason in rows:
            session.say(f"{f:<{wf}}  {a:<{wa}}  {state:<{ws}}  {step:>4}  {reason}")
    streaks = sorted((k, n) for k, n in table.streaks.items() if action is None or k[1] == action)
    if streaks:
        session.say("failing cycles in a row: " + ", ".join(
            f"{f} under {a} {n}" for (f, a), n in streaks))


@command("goals", ":goals", "the goal scenes, with successes and failures",
         "Each goal scene as a goal statement with its counts, and a comment with its success "
         "ratio; the best one (what the agent would track) is marked, and with a world the one "
         "being tracked now.", ":goals")
def _goals(session: Session, call: Call) -> None:
    from ..agent.goals import GoalList, success_ratio

    arity(call, 0, 0, ":goals")
    goals = session.learner.model.goals
    if not goals:
        session.say("no goal scenes (add one: goal g1: red(size=3000, x=80).)")
        return
    gl = session.agent.goals if session.agent is not None else GoalList(goals)
    best = gl.best()
    for g in goals:
        notes = [f"success ratio {success_ratio(g):.2f}"]
        if best is not None and g.name == best.name:
            notes.append("best")
        if gl.current == g.name:
            notes.append("tracked now")
        if g.name in gl.tried:
            notes.append("tried")
        session.say(f"{show(g)}   # {', '.join(notes)}")


@command("graph", ":graph RULE [--out FILE]", "the lineage around a rule as DOT or PNG",
         "The rule, its ancestors and descendants, its sibling and the other parents of its "
         "descendants, with an edge per rewrite (operation, step, cause). FILE ending in .dot "
         "gets DOT text (for Graphviz: dot -Tsvg), .png a picture drawn with matplotlib (a row per "
         "generation, rule text on the boxes, a legend); without --out the DOT text is printed.", ":graph F1.1.1 --out f111.png",
         args=("rule", "option", "file"))
def _graph(session: Session, call: Call) -> None:
    from . import graph

    args = arity(call, 1, 3, ":graph RULE [--out FILE]")
    name = rule_name(session, args[0])
    model = session.learner.model
    if len(args) == 1:
        session.say(graph.to_dot(model, name).rstrip("\n"))
        return
    if args[1].text != "--out":
        raise CommandError(f"expected --out FILE, not '{args[1].text}'", args[1].column)
    if len(args) < 3:
        raise CommandError("--out needs a file name ending in .dot or .png", call.end_column())
    path = args[2]
    try:
        kind = graph.write(model, name, path.text)
    except ValueError as e:
        raise CommandError(str(e), path.column) from None
    except OSError as e:
        raise CommandError(f"cannot write '{path.text}': {e.strerror or e}", path.column) from None
    n = graph.neighbourhood(model, name).number_of_nodes()
    session.say(f"wrote {path.text}: the lineage around {name} ({W.plural(n, 'rule')}) as {kind}")


@command("quit", ":quit", "leave the REPL", "Stop reading input. The model is not saved: use "
         ":save FILE first to keep it. Ctrl-D does the same. At a terminal, leaving with what "
         "was learned not saved says so first: :quit or Ctrl-D again leaves.", ":quit",
         aliases=("q", "exit"))
def _quit(session: Session, call: Call) -> None:
    arity(call, 0, 0, ":quit")
    session.quit = True


def _rule_text(rule) -> str:
    return f"{show_clause(rule.condition)} -> {rule.action} -> {show_clause(rule.prediction)}"


def percepts_text(scene: Scene) -> str:
    return "{" + format_percepts(scene.percepts) + "}"

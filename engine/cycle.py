"""One learning cycle's transition: the scenes before and after, compared once.

The scenes enter the model's scene store only when something refers to them
(a new rule's base, a surprise, a lineage edge), named by their own name when
they have a free one, else by step: ``t{k-1}`` before and ``t{k}`` after the
k-th cycle.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sbl_lang.terms import Scene

from .compare import Change, SceneDict, change_list

if TYPE_CHECKING:  # pragma: no cover
    from .model import Model


class Cycle:
    """The transition ``before -action-> after`` at one step, with its changes."""

    __slots__ = (
        "_changes",
        "_features",
        "_found",
        "_names",
        "action",
        "after",
        "after_scene",
        "before",
        "before_scene",
        "differing",
        "model",
        "step",
    )

    def __init__(self, model: Model, step: int, before_scene: Scene, action: str,
                 after_scene: Scene, before: SceneDict, after: SceneDict) -> None:
        self.model = model
        self.step = step
        self.action = action
        self.before_scene, self.after_scene = before_scene, after_scene
        self.before, self.after = before, after
        #: objects of the scene after whose attributes differ from the scene before (or new)
        self.differing: list[str] = []
        self._found = change_list(before, after, model.tol, self.differing)
        self._features = [f"{obj}.{attr}" for obj, attr, _ in self._found]
        self._changes: list[Change] | None = None  # made when asked for
        self._names: list[str | None] = [None, None]

    @property
    def changes(self) -> list[Change]:
        """Every change beyond tolerance, in the engine's order (:func:`compare.changes`)."""
        if self._changes is None:
            self._changes = [Change(obj, attr, op) for obj, attr, op in self._found]
        return self._changes

    def before_name(self) -> str:
        if self._names[0] is None:
            self._names[0] = self.model.store_scene(self.before_scene, f"t{self.step - 1}", self.before)
        return self._names[0]

    def after_name(self) -> str:
        if self._names[1] is None:
            self._names[1] = self.model.store_scene(self.after_scene, f"t{self.step}", self.after)
        return self._names[1]

    def names(self) -> tuple[str, str]:
        return (self.before_name(), self.after_name())

    def changed_features(self) -> list[str]:
        return list(self._features)

"""The Grasp task's judge: phases and reward from the plant's ground truth (never shown to the agent).

The agent sees frames or the vision's measurements; like the run's metrics, the
judge reads the truth. One step is one control period. Per step, with F the
true squeeze force (the jaws' mean, N), F_ref the reference force and D the
object's diameter:

- every phase: ``-0.1 |tips - object| / D`` (keep the object centred between the tips);
- ``grasp`` (jaws closing, then regulating): ``-min(|F - F_ref| / F_ref, 1)``, and
  ``-2 (F - (1 + band) F_ref) / F_ref`` above the band (overshoot costs double); a step
  within the band (``|F - F_ref| <= band F_ref``) counts towards the hold, one outside
  resets it; ``hold_steps`` in a row end the grasp: ``+5``, phase ``release``;
- ``release``: ``-0.1`` a step until the object is free (no jaw touching or bonded to it
  and the jaws' gap wider than D): ``+10``, terminated (success);
- a squeeze above ``max_force`` breaks the object: ``-10``, terminated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from mvsim.sim.state import GroundTruth

GRASP, RELEASE, DONE = "grasp", "release", "done"
CENTRING_WEIGHT = 0.1
OVERSHOOT_WEIGHT = 2.0
HELD_BONUS = 5.0
RELEASED_BONUS = 10.0
BROKEN_PENALTY = -10.0
RELEASE_STEP_COST = -0.1


@dataclass(frozen=True)
class Task:
    """What the judge asks: the reference force (N), its band (fraction), how long it is held
    (steps), the force that breaks the object (N) and the object's diameter (m)."""

    reference_force: float
    band: float
    hold_steps: int
    max_force: float
    diameter: float


@dataclass
class Judge:
    """The phase and the hold count of one episode; :meth:`score` advances them by one step."""

    task: Task
    phase: str = GRASP
    in_band: int = 0
    broken: bool = False

    def score(self, truth: GroundTruth) -> tuple[float, bool]:
        """(reward, terminated) of the step that ended in ``truth``."""
        t = self.task
        ex = truth.object_centre[0] - truth.tips_centre[0]
        ey = truth.object_centre[1] - truth.tips_centre[1]
        reward = -CENTRING_WEIGHT * math.hypot(ex, ey) / t.diameter
        force = truth.force
        if max(truth.contact_force) > t.max_force:
            self.broken, self.phase = True, DONE
            return reward + BROKEN_PENALTY, True
        if self.phase == GRASP:
            reward -= min(abs(force - t.reference_force) / t.reference_force, 1.0)
            reward -= OVERSHOOT_WEIGHT * max(force - (1.0 + t.band) * t.reference_force, 0.0) / t.reference_force
            self.in_band = self.in_band + 1 if abs(force - t.reference_force) <= t.band * t.reference_force else 0
            if self.in_band >= t.hold_steps:
                self.phase = RELEASE
                reward += HELD_BONUS
            return reward, False
        if self.phase == RELEASE:
            free = not any(truth.contact) and not any(truth.bonded) and 2.0 * truth.pose.jaw_gap > t.diameter
            if free:
                self.phase = DONE
                return reward + RELEASED_BONUS, True
            return reward + RELEASE_STEP_COST, False
        return reward, True

"""The social force model, in the form fitted to walking people (Moussaïd et al. 2009).

Helbing & Molnár (1995, Phys. Rev. E 51:4282) move a pedestrian by a *driving force* toward
its desired velocity, relaxing in τ, and *repulsive forces* from others. Moussaïd, Helbing,
Garnier, Johansson, Combe, Theraulaz (2009), "Experimental study of the behavioural mechanisms
underlying self-organization in human crowds", Proc. R. Soc. B 276:2755, measured the
interaction in controlled avoidance experiments and fitted a force that depends on where the
other is *relative to the direction of interaction*:

    D_ij = λ (v_i − v_j) + e_ij            (e_ij: unit vector from i to j)
    t_ij = D_ij / |D_ij|,  B = γ |D_ij|,  θ: the signed angle from t_ij to e_ij
    f_ij = −A e^(−d_ij / B) [ e^(−(n' B θ)²) t_ij + sign(θ) e^(−(n B θ)²) n_ij ]

with n_ij the left normal of t_ij, d_ij the distance, and A = 4.5 m/s², γ = 0.35, n = 2,
n' = 3, λ = 2 (their Table 1); the driving force (v0 e_goal − v)/τ with τ = 0.5 s. The first
term slows the walker, the second turns it away, more the more the other is to one side.

:class:`SocialForceModel` makes that a decision model: from the robot as perceived (moving on
at its perceived velocity), it integrates the walker's motion under the forces over the next
step and returns the velocity it reaches as the :class:`~biped.pedestrian.mpd.Intent`.

**Why not pysocialforce.** The package (1.1.2) implements this force, but takes θ as the
difference of two ``arctan2`` angles without wrapping it to (−π, π]: when t_ij and e_ij lie
on either side of the −x axis, θ is off by 2π, and the turning force vanishes or flips — so
its walkers avoid differently depending on which way the scene's x axis points (a test here
checks that this model's forces turn with the scene). Its driving force also aims at the
*maximum* speed (1.3 v0), not the preferred one, and its default time step is 1 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from biped.pedestrian.mpd import Intent, WalkerView, minimal_predicted_distance, taken_side
from biped.pedestrian.perception import Percept
from common.checks import check_in_range

__all__ = ["SocialForceModel", "SocialForceParameters", "interaction_force"]


@dataclass(frozen=True)
class SocialForceParameters:
    """The social force model's parameters (Moussaïd et al. 2009, Table 1, unless said).

    Attributes:
        strength_mps2: A, the interaction's strength [m/s²], in [0, 20].
        gamma: γ, how the interaction's range grows with the relative speed, in [0.05, 2].
        n: The angular term's width, in [0.5, 10].
        n_prime: The speed term's width, in [0.5, 10].
        lam: λ, the weight of the relative velocity in the interaction's direction, in
            [0, 10].
        relaxation_s: τ, how fast the walker returns to its desired velocity [s], in
            [0.1, 3].
        robot_extra_m: The robot is larger than a person by this much, taken off the
            distance [m], in [0, 1] (the PowerBot's half-width 0.34 m against ~0.25 m).
        horizon_s: How far ahead each decision integrates the motion [s], in [0.1, 2] (about
            a step).
        dt_s: The integration step [s], in [0.005, 0.2].
        max_speed_factor: The walker's speed is capped at this times its preferred one, in
            [1, 2].
        reacting_mps2: A robot's force above this makes the decision an avoidance [m/s²],
            in [0, 5].
    """

    strength_mps2: float = 4.5
    gamma: float = 0.35
    n: float = 2.0
    n_prime: float = 3.0
    lam: float = 2.0
    relaxation_s: float = 0.5
    robot_extra_m: float = 0.1
    horizon_s: float = 0.55
    dt_s: float = 0.05
    max_speed_factor: float = 1.3
    reacting_mps2: float = 0.1

    def __post_init__(self) -> None:
        check_in_range("strength_mps2", self.strength_mps2, 0.0, 20.0, "m/s²")
        check_in_range("gamma", self.gamma, 0.05, 2.0)
        check_in_range("n", self.n, 0.5, 10.0)
        check_in_range("n_prime", self.n_prime, 0.5, 10.0)
        check_in_range("lam", self.lam, 0.0, 10.0)
        check_in_range("relaxation_s", self.relaxation_s, 0.1, 3.0, "s")
        check_in_range("robot_extra_m", self.robot_extra_m, 0.0, 1.0, "m")
        check_in_range("horizon_s", self.horizon_s, 0.1, 2.0, "s")
        check_in_range("dt_s", self.dt_s, 0.005, 0.2, "s")
        check_in_range("max_speed_factor", self.max_speed_factor, 1.0, 2.0)
        check_in_range("reacting_mps2", self.reacting_mps2, 0.0, 5.0, "m/s²")


def interaction_force(
    position: np.ndarray,
    velocity: np.ndarray,
    other_position: np.ndarray,
    other_velocity: np.ndarray,
    parameters: SocialForceParameters,
    extra_m: float = 0.0,
) -> np.ndarray:
    """The force on a walker from another (Moussaïd et al. 2009, see the module) [m/s²].

    Args:
        position: The walker's position [m].
        velocity: Its velocity [m/s].
        other_position: The other's position [m].
        other_velocity: The other's velocity [m/s].
        parameters: A, γ, n, n', λ.
        extra_m: Taken off the distance (a body larger than a person's) [m].
    """
    p = parameters
    offset = np.asarray(other_position, dtype=float) - np.asarray(position, dtype=float)
    distance = float(np.hypot(*offset))
    if distance < 1e-9:
        return np.zeros(2)
    e = offset / distance
    interaction = p.lam * (np.asarray(velocity) - np.asarray(other_velocity)) + e
    length = float(np.hypot(*interaction))
    if length < 1e-9:
        return np.zeros(2)
    t = interaction / length
    normal = np.array([-t[1], t[0]])
    # The signed angle from t to e, wrapped to (−π, π] (atan2 of the cross and dot products).
    theta = math.atan2(t[0] * e[1] - t[1] * e[0], float(t @ e))
    b = p.gamma * length
    d = max(distance - extra_m, 0.0)
    decay = math.exp(-d / b)
    speed_term = math.exp(-((p.n_prime * b * theta) ** 2))
    angle_term = math.exp(-((p.n * b * theta) ** 2))
    sign = 0.0 if theta == 0.0 else math.copysign(1.0, theta)
    return -p.strength_mps2 * decay * (speed_term * t + sign * angle_term * normal)


class SocialForceModel:
    """The social force model as a decision model (see the module's docstring).

    Args:
        parameters: The model's parameters.
        reaction_distance_m: It does not react to a robot further than this when seen
            (:meth:`~biped.pedestrian.mpd.WalkerView.distance_when_seen`) [m].
    """

    name = "social-force"

    def __init__(
        self, parameters: SocialForceParameters, *, reaction_distance_m: float = 6.0
    ) -> None:
        self.parameters = parameters
        self.reaction_distance_m = reaction_distance_m
        self.side = 0
        self.adapting = False

    def decide(self, me: WalkerView, robot: Percept | None) -> Intent:
        """The velocity reached over the next step under the forces, as an intent."""
        p = self.parameters
        goal = me.goal_heading_rad
        if robot is None or me.distance_when_seen(robot) > self.reaction_distance_m:
            reason = "passed" if self.adapting else "goal"
            self.adapting, self.side = False, 0
            return Intent(goal, me.preferred_speed_mps, reason)
        position = np.array(me.xy, dtype=float)
        velocity = me.speed_mps * np.array([math.cos(me.heading_rad), math.sin(me.heading_rad)])
        other, other_velocity = np.array(robot.xy, dtype=float), np.array(robot.velocity)
        mpd, _ = minimal_predicted_distance(other - position, other_velocity - velocity)
        cap = p.max_speed_factor * me.preferred_speed_mps
        steps = max(1, round(p.horizon_s / p.dt_s))
        strongest = 0.0
        for _ in range(steps):
            to_goal = me.goal_xy - position
            direction = to_goal / max(float(np.hypot(*to_goal)), 1e-9)
            drive = (me.preferred_speed_mps * direction - velocity) / p.relaxation_s
            push = interaction_force(
                position, velocity, other, other_velocity, p, extra_m=p.robot_extra_m
            )
            strongest = max(strongest, float(np.hypot(*push)))
            velocity = velocity + (drive + push) * p.dt_s
            speed = float(np.hypot(*velocity))
            if speed > cap:
                velocity = velocity * (cap / speed)
            position = position + velocity * p.dt_s
            other = other + other_velocity * p.dt_s
        heading = float(math.atan2(velocity[1], velocity[0]))
        speed = float(np.hypot(*velocity))
        reacting = strongest >= p.reacting_mps2
        changed = reversed_ = False
        if reacting:
            self.side, changed, reversed_ = taken_side(self.side, heading, goal)
        elif self.adapting:
            self.side = 0
        reason = "avoid" if reacting else ("passed" if self.adapting else "goal")
        self.adapting = reacting
        return Intent(
            heading,
            speed,
            reason,
            side=self.side if reacting else 0,
            changed=changed,
            reversed=reversed_,
            mpd_m=float(mpd),
            adapting=reacting,
        )

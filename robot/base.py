"""Differential drive: commands clipped to the PowerBot's limits, motion integrated exactly.

A differential-drive base moving at speed v and turn rate ω for dt follows an arc, exactly:

    θ' = θ + ω dt
    x' = x + (v / ω) (sin θ' - sin θ),   y' = y - (v / ω) (cos θ' - cos θ)     (ω ≠ 0)
    x' = x + v dt cos θ,                 y' = y + v dt sin θ                   (ω = 0)

Commands are clipped, in this order, to the acceleration limits (from the previous applied
command), to the speed and turn-rate limits, and to each wheel's speed limit; every clip is
reported by name, so a controller's test can see when the robot could not do what it asked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["BaseState", "DifferentialDrive", "DriveLimits", "DriveStep"]

_STRAIGHT_EPSILON = 1e-9


_SPAN_M = 1e3
"""A robot's start lies within this of the world's origin [m] (scenes do too)."""


@dataclass(frozen=True)
class DriveLimits:
    """Limits of the base (defaults: the PowerBot in ARIA's parameter file).

    Attributes:
        max_speed_mps: |v| limit [m/s]; PowerBot 2.0.
        max_turn_rate_radps: |ω| limit [rad/s]; PowerBot 360 °/s.
        max_acceleration_mps2: |dv/dt| limit [m/s²]; configurable (ARIA default 0.5-1).
        max_turn_acceleration_radps2: |dω/dt| limit [rad/s²]; configurable.
        max_wheel_speed_mps: |wheel rim speed| limit [m/s].
    """

    max_speed_mps: float = 2.0
    max_turn_rate_radps: float = math.radians(360.0)
    max_acceleration_mps2: float = 1.0
    max_turn_acceleration_radps2: float = math.radians(300.0)
    max_wheel_speed_mps: float = 2.0

    def __post_init__(self) -> None:
        for name in (
            "max_speed_mps",
            "max_turn_rate_radps",
            "max_acceleration_mps2",
            "max_turn_acceleration_radps2",
            "max_wheel_speed_mps",
        ):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")

    def check(self, state: BaseState) -> None:
        """Refuse a state the base cannot be in: a pose out of reach, a speed beyond the limits.

        A position is out of reach beyond 1 km of the world's origin (where scenes lie).

        Raises:
            ValueError: Naming the field (``x_m``, ``y_m``, ``yaw_rad``, ``v_mps`` or
                ``omega_radps``), its valid range and the value.
        """
        for name in ("x_m", "y_m", "yaw_rad"):
            value = getattr(state, name)
            if not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value}")
        for name in ("x_m", "y_m"):
            value = getattr(state, name)
            if not abs(value) <= _SPAN_M:
                raise ValueError(f"{name} must be in [-{_SPAN_M:g}, {_SPAN_M:g}] m, got {value:g}")
        v = self.max_speed_mps
        if not abs(state.v_mps) <= v:
            raise ValueError(f"v_mps must be in [-{v:g}, {v:g}] m/s, got {state.v_mps:g}")
        w = self.max_turn_rate_radps
        if not abs(state.omega_radps) <= w:
            raise ValueError(
                f"omega_radps must be in [-{math.degrees(w):g}, {math.degrees(w):g}] deg/s, "
                f"got {math.degrees(state.omega_radps):g} deg/s"
            )


@dataclass(frozen=True)
class BaseState:
    """Pose and velocity of the base in the world frame.

    Attributes:
        x_m: Turning centre x [m].
        y_m: Turning centre y [m].
        yaw_rad: Heading, anticlockwise from x [rad].
        v_mps: Forward speed [m/s].
        omega_radps: Turn rate, anticlockwise positive [rad/s].
    """

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_rad: float = 0.0
    v_mps: float = 0.0
    omega_radps: float = 0.0


@dataclass(frozen=True)
class DriveStep:
    """The result of one :meth:`DifferentialDrive.step`.

    Attributes:
        state: The state after the step.
        commanded: (v, ω) asked for [m/s, rad/s].
        applied: (v, ω) actually driven [m/s, rad/s].
        clipped: Names of the limits that changed the command, in the order applied.
    """

    state: BaseState
    commanded: tuple[float, float]
    applied: tuple[float, float]
    clipped: tuple[str, ...]


class DifferentialDrive:
    """A differential-drive base.

    Args:
        limits: Speed and acceleration limits.
        wheel_separation_m: Distance between the drive wheels [m] (PowerBot: from its URDF).
    """

    def __init__(self, limits: DriveLimits | None = None, wheel_separation_m: float = 0.56) -> None:
        if not (wheel_separation_m > 0.0):
            raise ValueError(f"wheel_separation_m must be > 0, got {wheel_separation_m!r}")
        self.limits = limits if limits is not None else DriveLimits()
        self.wheel_separation_m = wheel_separation_m

    def wheel_speeds(self, v_mps: float, omega_radps: float) -> tuple[float, float]:
        """Left and right wheel rim speeds [m/s] for (v, ω)."""
        half = self.wheel_separation_m / 2
        return v_mps - omega_radps * half, v_mps + omega_radps * half

    def clip(
        self, v_mps: float, omega_radps: float, previous: BaseState, dt_s: float
    ) -> tuple[float, float, tuple[str, ...]]:
        """The command the base can follow, and which limits cut it."""
        limits = self.limits
        clipped: list[str] = []
        v, w = float(v_mps), float(omega_radps)
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"command must be finite, got v={v_mps!r}, omega={omega_radps!r}")
        dv_max = limits.max_acceleration_mps2 * dt_s
        dw_max = limits.max_turn_acceleration_radps2 * dt_s
        if abs(v - previous.v_mps) > dv_max:
            v = previous.v_mps + math.copysign(dv_max, v - previous.v_mps)
            clipped.append("max_acceleration_mps2")
        if abs(w - previous.omega_radps) > dw_max:
            w = previous.omega_radps + math.copysign(dw_max, w - previous.omega_radps)
            clipped.append("max_turn_acceleration_radps2")
        if abs(v) > limits.max_speed_mps:
            v = math.copysign(limits.max_speed_mps, v)
            clipped.append("max_speed_mps")
        if abs(w) > limits.max_turn_rate_radps:
            w = math.copysign(limits.max_turn_rate_radps, w)
            clipped.append("max_turn_rate_radps")
        fastest = max(abs(s) for s in self.wheel_speeds(v, w))
        if fastest > limits.max_wheel_speed_mps:
            scale = limits.max_wheel_speed_mps / fastest
            v, w = v * scale, w * scale
            clipped.append("max_wheel_speed_mps")
        return v, w, tuple(clipped)

    def step(self, state: BaseState, v_mps: float, omega_radps: float, dt_s: float) -> DriveStep:
        """Drive (v, ω), clipped to the limits, for dt along the exact arc.

        Args:
            state: Where the base is and how it moves now.
            v_mps: Commanded forward speed [m/s].
            omega_radps: Commanded turn rate [rad/s].
            dt_s: Duration [s], > 0.
        """
        if not (dt_s > 0.0):
            raise ValueError(f"dt_s must be > 0, got {dt_s!r}")
        v, w, clipped = self.clip(v_mps, omega_radps, state, dt_s)
        yaw = state.yaw_rad + w * dt_s
        if abs(w) < _STRAIGHT_EPSILON:
            x = state.x_m + v * dt_s * math.cos(state.yaw_rad)
            y = state.y_m + v * dt_s * math.sin(state.yaw_rad)
        else:
            radius = v / w
            x = state.x_m + radius * (math.sin(yaw) - math.sin(state.yaw_rad))
            y = state.y_m - radius * (math.cos(yaw) - math.cos(state.yaw_rad))
        new_state = BaseState(x, y, math.remainder(yaw, math.tau), v, w)
        return DriveStep(new_state, (float(v_mps), float(omega_radps)), (v, w), clipped)

"""The packages' exceptions cross process boundaries: a worker's error reaches the caller."""

from __future__ import annotations

import pickle
from concurrent.futures import ProcessPoolExecutor

import pytest

from biped.errors import FrameNotFound, GaitInfeasible, UnsupportedJoint
from control.errors import SituationOutOfOrder, UnknownController
from robot.errors import UnknownPreset
from validation.errors import UnknownScenario
from world.errors import UnknownScene

ERRORS = [
    FrameNotFound("toe", ["ankle", "knee"]),
    UnsupportedJoint("j", "helical", ("revolute", "prismatic")),
    GaitInfeasible("Infeasible_Problem_Detected", "a swing from 0.180 m behind"),
    UnknownPreset("lms", ["sick-lms200"]),
    UnknownController("fast", ("guidance", "none")),
    SituationOutOfOrder(1.0, 2.0),
    UnknownScenario("sideways", ["head-on", "crossing"]),
    UnknownScene("garden", ["empty", "office"]),
]


@pytest.mark.parametrize("error", ERRORS, ids=lambda e: type(e).__name__)
def test_every_error_with_its_own_arguments_pickles_to_the_same_error(error: Exception) -> None:
    copy = pickle.loads(pickle.dumps(error))
    assert type(copy) is type(error)
    assert str(copy) == str(error)
    assert vars(copy) == vars(error)


def _infeasible(status: str) -> None:
    raise GaitInfeasible(status, "a swing from 0.180 m behind to 0.080 m ahead")


def test_an_error_raised_in_a_worker_process_reaches_the_caller_as_itself() -> None:
    # Before, the pool broke ("a process ... terminated abruptly") and the error was lost.
    with ProcessPoolExecutor(1) as pool, pytest.raises(GaitInfeasible, match=r"0\.080 m ahead"):
        pool.submit(_infeasible, "Infeasible_Problem_Detected").result()

"""A Ctrl-C survives the libraries that catch it (trimesh's import, CasADi's IPOPT)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import threading
from collections.abc import Iterator

import pytest

from common.interrupts import interrupts_kept, noting_interrupts


@pytest.fixture
def python_handler() -> Iterator[None]:
    """Ctrl-C raising KeyboardInterrupt, as in a command run from a terminal."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def _a_library_that_swallows_it() -> None:
    """What trimesh's optional imports do: ``except BaseException`` around the work."""
    try:
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(1000):  # the handler runs between bytecodes
            pass
    except BaseException:
        pass


def test_a_ctrl_c_caught_inside_the_block_is_raised_after_it(python_handler: None) -> None:
    with pytest.raises(KeyboardInterrupt), interrupts_kept():
        _a_library_that_swallows_it()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_ctrl_c_the_block_then_fails_for_is_raised_instead_of_the_failure(
    python_handler: None,
) -> None:
    # trimesh keeps a placeholder for the import the Ctrl-C broke, and then fails on it.
    with pytest.raises(KeyboardInterrupt), interrupts_kept():
        _a_library_that_swallows_it()
        raise TypeError("unsupported operand type(s) for |: 'ExceptionWrapper' and 'NoneType'")


def test_a_failure_without_a_ctrl_c_is_the_failure(python_handler: None) -> None:
    with pytest.raises(TypeError), interrupts_kept():
        raise TypeError("a fault of its own")


def test_without_a_ctrl_c_the_block_runs_through(python_handler: None) -> None:
    with interrupts_kept():
        value = sum(range(10))
    assert value == 45
    with noting_interrupts() as noted:
        pass
    assert noted == []


def test_the_swallowing_library_alone_loses_it(python_handler: None) -> None:
    # The reference: without the guard the Ctrl-C is gone, as it was in trimesh's import.
    _a_library_that_swallows_it()


def test_outside_the_main_thread_nothing_changes() -> None:
    seen: list[object] = []

    def work() -> None:
        with noting_interrupts() as noted:
            seen.append(noted)

    thread = threading.Thread(target=work)
    thread.start()
    thread.join()
    assert seen == [[]]


@pytest.mark.parametrize(
    "module",
    [
        "trimesh.voxel",  # caught, and the import runs on
        "trimesh.path",  # caught, and the import then fails with a TypeError
    ],
)
def test_ctrl_c_during_the_mesh_library_import_stops_the_program(module: str) -> None:
    # The signal is sent from inside the import (trimesh's own optional imports catch it):
    # the program must stop there, not import on, and not fail for it.
    script = textwrap.dedent(
        """
        import os, signal, sys
        signal.signal(signal.SIGINT, signal.default_int_handler)

        class Hook:
            def find_spec(self, name, path=None, target=None):
                if name == "MODULE":  # imported in one of its try-blocks
                    os.kill(os.getpid(), signal.SIGINT)
                return None

        sys.meta_path.insert(0, Hook())
        try:
            import biped.source
        except KeyboardInterrupt:
            print("stopped")
        else:
            print("imported on")
        """
    ).replace("MODULE", module)
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, check=True
    )
    assert done.stdout.strip() == "stopped", done.stderr

"""Ctrl-C kept through code that would lose it.

Two libraries the lab calls turn a Ctrl-C into something else:

- CasADi checks for signals inside IPOPT and turns the ``KeyboardInterrupt`` into a
  ``RuntimeError`` (``NonIpopt_Exception_Thrown``): without a note, the walk would be blamed
  for the user's Ctrl-C (:func:`noting_interrupts`);
- trimesh wraps its optional imports in ``except BaseException`` (to fail later, on use): a
  Ctrl-C during ``import trimesh`` — a second of the start of every command that builds a body
  — is caught there and lost, and the command runs on, or fails later for it
  (:func:`interrupts_kept`).

Both only act where Ctrl-C raises ``KeyboardInterrupt`` as usual: the main thread, with
Python's own handler. Elsewhere (a worker that ignores SIGINT, a thread) they change nothing.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["interrupts_kept", "noting_interrupts"]


@contextlib.contextmanager
def noting_interrupts() -> Iterator[list[bool]]:
    """Note a Ctrl-C that arrives inside the block (the yielded list is non-empty then).

    The ``KeyboardInterrupt`` is raised as usual; the note tells the caller, after whatever
    the library made of it, that the user asked to stop.
    """
    noted: list[bool] = []
    if threading.current_thread() is not threading.main_thread() or (
        signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield noted
        return

    def note(signum: int, frame: object) -> None:
        noted.append(True)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, note)
    try:
        yield noted
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@contextlib.contextmanager
def interrupts_kept() -> Iterator[None]:
    """Raise ``KeyboardInterrupt`` if a Ctrl-C arrived in the block and was caught there.

    Also when the block then failed for it: trimesh, having swallowed a Ctrl-C in one optional
    import, uses the placeholder it kept in a type annotation, and its import ends in a
    ``TypeError`` that would be reported as a fault of the lab.
    """
    with noting_interrupts() as noted:
        try:
            yield
        except Exception:
            if noted:
                raise KeyboardInterrupt from None
            raise
    if noted:
        raise KeyboardInterrupt

"""The live window's clock: how many steps a frame takes, and what speed the window reached.

Whatever draws the window (Qt and OpenGL in :mod:`sim3d.apps.gl_window`, matplotlib in
:mod:`sim3d.apps.viewer`), a frame is the same: apply the changes the controls asked for,
simulate the wall time since the last frame times the speed asked for, within a budget that
keeps the window responsive, then draw. The simulation keeps its fixed ``dt``; when its steps do
not fit in the budget, the time owed is dropped and the achieved speed says so ("0.4× real
time") instead of the run slowing down silently.
"""

import time
from collections import deque

from ..core.errors import one_line

__all__ = ["FRAME_SECONDS", "Playback"]

#: The time between frames that the window asks for [s] (60 frames a second).
FRAME_SECONDS = 1 / 60
#: The share of a frame that simulation steps may take at least; the rest is for drawing...
STEP_BUDGET = 0.4
#: ... and, when the steps fall behind, they may take all of a frame at this rate but for the
#: time drawing takes: the window stays at about 30 frames a second and gets as near real time as it can.
SLOWEST_FRAME = 1 / 31
#: A frame never simulates more than this much wall time (after a pause of the event loop).
MAX_ELAPSED = 0.1
#: Below this share of the speed asked for, the window says that it is behind.
BEHIND = 0.9


class Playback:
    """The frames of a :class:`~sim3d.apps.live.LiveRun` ``live``, on the wall ``clock`` [s]
    (tests pass their own)."""

    def __init__(self, live, clock=time.perf_counter):
        self.live, self.clock = live, clock
        self.playing, self.speed = True, 1.0
        self.frames, self.simulated, self.started = 0, 0.0, None
        self._last = None
        self._recent = deque(maxlen=60)          # (wall seconds, simulated seconds) of the last frames played
        self._frame_times = deque(maxlen=60)     # wall seconds of the last frames
        self._pending: dict = {}
        self._owed = 0.0                         # simulated time a frame asked for but did not get [s]
        self._drawing_time = 0.0                 # what a frame takes but for its steps and its wait, lately [s]
        self._stepping = 0.0                     # what the last frame's steps took [s]
        self._waited = 0.0                       # how long the timer was asked to wait after it [s]
        self._due = None                         # when the next frame is due on the clock [s]
        self._step_cost = 1e-4                   # what a step takes, lately [s]
        #: frames in which the window said that it was behind
        self.frames_behind = 0

    def ask(self, **changes) -> None:
        """Scene values (``km``, ``dt``, ``integrator``...) to set at the start of the next frame:
        a slider dragged across many values builds one model a frame, not one a value."""
        self._pending.update(changes)

    def forget_asked(self) -> None:
        self._pending.clear()

    def apply_asked(self) -> None:
        if self._pending:
            changes, self._pending = self._pending, {}
            self.live.change(**changes)

    def advance(self) -> float:
        """A frame's simulation: the changes asked for, then the steps for the wall time since
        the last frame, within what the frame leaves them (the time since the last frame less
        its steps and its wait is what drawing costs, the toolkit's own work included); returns
        the frame's start on the clock [s]."""
        now = self.clock()
        if self.started is None:
            self.started = now
        wall = now - self._last if self._last is not None else FRAME_SECONDS
        if self._last is not None:              # drawing, and the toolkit's own work: all but steps and wait
            other = max(wall - self._stepping - self._waited, 0.0)
            self._drawing_time = 0.9 * self._drawing_time + 0.1 * other      # a running mean
        self._last = now
        self.apply_asked()
        advanced = 0.0
        if self.playing and self.live.blow_up is None:
            budget = max(STEP_BUDGET * FRAME_SECONDS, SLOWEST_FRAME - self._drawing_time)
            advanced = self._simulate(min(wall, MAX_ELAPSED), deadline=now + budget)
        self._stepping = self.clock() - now
        if self.playing:
            self._recent.append((wall, advanced))
        self._frame_times.append(wall)
        self.frames += 1
        self.frames_behind += self.behind()
        return now

    def wait_ms(self, started: float) -> int:
        """How long the window's timer waits after a frame that began at ``started`` [ms]: until
        the next frame is due, the frames due every :data:`FRAME_SECONDS` on the clock (not
        that long after each frame's end, which would drift below 60 a second), and never
        early to catch up after a slow frame."""
        now = self.clock()
        due = (self._due if self._due is not None else started) + FRAME_SECONDS
        self._due = max(due, now)
        wait = max(1, round(1000 * (self._due - now)))
        self._waited = wait / 1000
        return wait

    def _simulate(self, elapsed: float, deadline: float) -> float:
        """Steps for ``speed * elapsed`` simulated seconds, until ``deadline``; returns the
        simulated time advanced [s]."""
        live = self.live
        dt = live.scene.dt
        wanted = self.speed * elapsed + self._owed
        steps = int(wanted / dt + 1e-9)
        taken = 0
        now = self.clock()
        while taken < steps and live.blow_up is None and now < deadline:
            # a few steps at a time, as many as fit before the deadline: the clock is read
            # between them, and a large grid's steps do not run far past it
            count = int(min(8, steps - taken, max(1, (deadline - now) / self._step_cost)))
            done = live.step(count)
            taken += done
            later = self.clock()
            if done:
                self._step_cost = 0.8 * self._step_cost + 0.2 * (later - now) / done
            now = later
        self._owed = wanted - taken * dt if taken == steps else 0.0      # behind: drop it, say so
        if live.blow_up is not None:
            self.playing = False
        self.simulated += taken * dt
        return taken * dt

    def step_once(self) -> None:
        """Pause, then take one step of dt."""
        self.playing = False
        self.apply_asked()
        self.simulated += self.live.step(1) * self.live.scene.dt

    def achieved_speed(self) -> float | None:
        """Simulated seconds per wall second over the last second or so of play (None before)."""
        wall = sum(e for e, _ in self._recent)
        return sum(a for _, a in self._recent) / wall if wall >= 0.5 else None

    def behind(self) -> bool:
        """Whether the window plays clearly slower than the speed asked for."""
        achieved = self.achieved_speed()
        return self.playing and achieved is not None and achieved < BEHIND * self.speed

    def fps(self) -> float:
        """Frames per second over the last frames."""
        wall = sum(self._frame_times)
        return len(self._frame_times) / wall if wall > 0 else 0.0

    def summary(self) -> str:
        """``N frames in S s (F fps), simulated T s (R× real time)``, and ``; said it was behind
        in B frames`` if it did."""
        wall = (self._last - self.started) if self.started is not None else 0.0
        fps = (self.frames - 1) / wall if wall > 0 else 0.0
        ratio = self.simulated / wall if wall > 0 else 0.0
        return (f"{self.frames} frames in {wall:.2f} s ({fps:.1f} fps), "
                f"simulated {self.simulated:.3g} s ({ratio:.2f}× real time)"
                + (f"; said it was behind in {self.frames_behind} frames" if self.frames_behind else ""))

    def words(self) -> tuple[str, str, str]:
        """What the window says now: its title, its status line and its warning ('' if none)."""
        live = self.live
        scene = live.scene
        title = f"{one_line(scene.name)}: {scene.integrator}, dt = {scene.dt:.3g} s"
        achieved = self.achieved_speed()
        speed = f"{achieved if achieved is not None else self.speed:.2g}× real time" if self.playing else "paused"
        status = f"t = {live.state.t:.3f} s   {speed}   (asked {self.speed:g}×)   {self.fps():.0f} fps"
        message = live.blow_up or live.warning() or ""
        if live.blow_up:
            message = "paused: " + live.blow_up + " — press reset (r)"
        elif self.behind():
            behind = f"behind: the computer cannot keep up: {achieved:.2g}× real time"
            message = f"{message}; {behind}" if message else behind
        return title, status, message

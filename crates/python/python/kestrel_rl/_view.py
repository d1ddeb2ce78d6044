"""What ``render()`` needs beyond the Rust renderer: the render modes on offer, the image
size, and the window of ``render_mode="human"``.

Frames are drawn in Rust on the CPU (kestrel-render: the replay page's scene, flat-shaded,
a camera that follows the robot), so ``"rgb_array"`` needs no GPU and no display.
``"human"`` shows them in a pygame window; it is offered only where pygame is installed and
a display exists (``DISPLAY`` or ``WAYLAND_DISPLAY`` on Linux, or an ``SDL_VIDEODRIVER``
chosen explicitly), so that Gymnasium's ``check_env``, which makes the env in every
declared mode, passes on a headless machine.
"""

from __future__ import annotations

import importlib.util
import os
import sys
from typing import Any

import numpy as np

#: Gymnasium's MuJoCo environments' default frame size.
DEFAULT_SIZE = 480


def _display_exists() -> bool:
    if os.environ.get("SDL_VIDEODRIVER"):
        return True
    if sys.platform.startswith("linux") or "bsd" in sys.platform:
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True  # macOS and Windows always have one


def render_modes() -> list[str]:
    """``["rgb_array"]``, and ``"human"`` where pygame and a display are there."""
    human = importlib.util.find_spec("pygame") is not None and _display_exists()
    return ["rgb_array", "human"] if human else ["rgb_array"]


def check_render(render_mode: str | None, modes: list[str], width: Any, height: Any) -> None:
    """Refuses a render mode or size the env cannot honour, saying why."""
    if render_mode is not None and render_mode not in modes:
        why = (
            " (human needs pygame, `pip install pygame`, and a display)"
            if render_mode == "human"
            else ""
        )
        raise ValueError(f"render_mode={render_mode!r}: expected one of {modes}{why}")
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise ValueError(f"{name}={value!r}: expected a positive number of pixels")


class Window:
    """A pygame window showing RGB frames at a given rate."""

    def __init__(self, title: str, fps: float) -> None:
        self._title = title
        self._fps = fps
        self._screen: Any = None
        self._clock: Any = None

    def show(self, frame: np.ndarray) -> None:
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        import pygame

        height, width = frame.shape[:2]
        if self._screen is None:
            pygame.init()
            pygame.display.init()
            pygame.display.set_caption(self._title)
            self._screen = pygame.display.set_mode((width, height))
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        surface = pygame.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
        self._screen.blit(surface, (0, 0))
        pygame.display.flip()
        self._clock.tick(self._fps)

    def close(self) -> None:
        if self._screen is not None:
            import pygame

            pygame.display.quit()
            self._screen = None

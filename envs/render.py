"""Top-down 2.5D picture of a site as an RGB array, and GIFs of whole episodes.

Blocks are shaded by the height of their column (darker = higher), robots are coloured by status
and show the block they carry; depots, chargers and a progress bar of the structure are drawn.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import imageio.v2 as imageio
import numpy as np
from PIL import Image, ImageDraw

from .core import EnvCore, Transition
from .site import Site, Status

_STATUS_COLOURS = {
    Status.IDLE: (255, 255, 255),
    Status.TO_DEPOT: (80, 160, 255),
    Status.QUEUE_DEPOT: (40, 90, 200),
    Status.PICKING: (40, 90, 200),
    Status.TO_SITE: (60, 200, 90),
    Status.PLACING: (20, 140, 50),
    Status.TO_CHARGER: (250, 220, 60),
    Status.QUEUE_CHARGER: (220, 170, 20),
    Status.CHARGING: (220, 170, 20),
    Status.WAITING: (180, 180, 180),
    Status.FAILED: (230, 60, 50),
    Status.DEAD: (90, 20, 20),
}
_BAR = 28  # progress-bar strip height (px)


def render_site(site: Site, size: int = 480) -> np.ndarray:
    """(size + 28, size, 3) uint8 image of the site's current state."""
    half = site.cfg.site.size / 2
    scale = size / (2 * half)

    def px(xy: np.ndarray) -> tuple[float, float]:
        return float((xy[0] + half) * scale), float((half - xy[1]) * scale)

    img = Image.new("RGB", (size, size + _BAR), (235, 225, 205))
    draw = ImageDraw.Draw(img)
    hx, hy = site.layout.keepout
    draw.rectangle([px((-hx, hy)), px((hx, -hy))], outline=(160, 150, 130))
    b = site.structure.block_size / 2
    n_layers = site.structure.n_layers
    tops = site.state.column_top
    for col, xy in enumerate(site.scenario.column_xy):
        box = [px(xy + (-b, b)), px(xy + (b, -b))]
        if tops[col] > 0:
            level = tops[col] / (n_layers * site.structure.block_size)
            shade = int(200 - 150 * level)
            draw.rectangle(box, fill=(shade, shade, int(shade * 1.1) % 256), outline=(30, 30, 30))
        else:
            draw.rectangle(box, outline=(190, 180, 160))
    for xy in site.layout.depots:
        draw.rectangle([px(xy + (-0.5, 0.5)), px(xy + (0.5, -0.5))], fill=(150, 100, 60))
    for xy in site.layout.chargers:
        draw.rectangle([px(xy + (-0.5, 0.5)), px(xy + (0.5, -0.5))], fill=(250, 230, 90), outline=(120, 100, 0))
    r = site.cfg.robot.radius
    st = site.state
    for i in range(site.n):
        p = st.pos[i]
        draw.ellipse([px(p + (-r, r)), px(p + (r, -r))], fill=_STATUS_COLOURS[int(st.status[i])], outline=(0, 0, 0))
        if st.carry[i]:
            c = r / 2
            draw.rectangle([px(p + (-c, c)), px(p + (c, -c))], fill=(150, 100, 60))
        battery = st.battery[i] / st.battery_capacity[i]
        x0, y0 = px(p + (-r, -r - 0.15))
        draw.line([(x0, y0), (x0 + battery * 2 * r * scale, y0)], fill=(0, 150, 0), width=2)
    share = site.n_placed / site.n_blocks
    draw.rectangle([4, size + 6, size - 4, size + _BAR - 6], outline=(0, 0, 0), fill=(255, 255, 255))
    draw.rectangle([4, size + 6, 4 + share * (size - 8), size + _BAR - 6], fill=(60, 160, 80))
    draw.text((8, size + 8), f"t={site.time:6.1f}s  {site.n_placed}/{site.n_blocks} blocks", fill=(0, 0, 0))
    return np.asarray(img, dtype=np.uint8)


def write_episode_gif(
    core: EnvCore,
    choose: Callable[[Transition], np.ndarray],
    path: str | Path,
    seed: int = 0,
    fps: int = 8,
    max_frames: int = 2000,
) -> int:
    """Run one episode, ``choose(transition) -> actions`` at every decision epoch, and write it as
    a GIF. Returns the number of frames written (one per decision epoch plus the first)."""
    tr = core.reset(seed)
    frames = [render_site(core.site)]
    while not (tr.terminated or tr.truncated) and len(frames) < max_frames:
        tr = core.step(choose(tr))
        frames.append(render_site(core.site))
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimsave(path, frames, duration=1.0 / fps, loop=0)
    return len(frames)

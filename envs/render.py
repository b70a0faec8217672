"""Top-down 2.5D picture of a site as an RGB array, and GIFs of whole episodes.

Blocks are coloured by the type of their column's top block and shaded by the column's height
(darker = higher); robots are coloured by status, heavy carriers (robots that can carry the site's
heaviest block, when the fleet has two classes) drawn with a thick ring, and show the block they
carry in its type's colour; depots carry a mark per stocked type and, with deliveries, the blocks
in stock. Below the site: a progress bar of the structure and a legend of the block types, the
robot classes and the status colours.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable

import imageio.v2 as imageio
import numpy as np
from PIL import Image, ImageDraw

from .core import EnvCore, Transition
from .deliveries import UNLIMITED
from .site import BlockState, Site, Status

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
_LEGEND = 34  # legend strip height (px)
_TYPE_COLOURS = ((150, 100, 60), (70, 110, 190), (190, 70, 150), (90, 160, 90), (200, 140, 40), (110, 110, 110))
_LEGEND_STATUS = ((Status.IDLE, "idle"), (Status.TO_DEPOT, "to depot"), (Status.TO_SITE, "to site"),
                  (Status.PLACING, "placing"), (Status.CHARGING, "charging"), (Status.FAILED, "failed"))


def _type_colour(block_type: int, level: float = 0.0) -> tuple[int, int, int]:
    """The colour of a block type, darkened by ``level`` (0 ground, 1 the top layer)."""
    base = _TYPE_COLOURS[block_type % len(_TYPE_COLOURS)]
    return tuple(int(c * (1.0 - 0.55 * level)) for c in base)


def render_site(site: Site, size: int = 480) -> np.ndarray:
    """(size + 62, size, 3) uint8 image of the site's current state: the site, the progress bar
    and the legend."""
    half = site.cfg.site.size / 2
    scale = size / (2 * half)

    def px(xy: np.ndarray) -> tuple[float, float]:
        return float((xy[0] + half) * scale), float((half - xy[1]) * scale)

    img = Image.new("RGB", (size, size + _BAR + _LEGEND), (235, 225, 205))
    draw = ImageDraw.Draw(img)
    hx, hy = site.layout.keepout
    draw.rectangle([px((-hx, hy)), px((hx, -hy))], outline=(160, 150, 130))
    st, sc = site.state, site.scenario
    b = site.structure.block_size / 2
    n_layers = site.structure.n_layers
    top_type = np.zeros(len(sc.column_xy), dtype=np.int64)
    placed = st.block_state == BlockState.PLACED  # blocks are in layer order: the last write is the top
    top_type[sc.block_column[placed]] = st.block_type[placed]
    for col, xy in enumerate(sc.column_xy):
        box = [px(xy + (-b, b)), px(xy + (b, -b))]
        if st.column_top[col] > 0:
            level = st.column_top[col] / (n_layers * site.structure.block_size)
            draw.rectangle(box, fill=_type_colour(int(top_type[col]), level), outline=(30, 30, 30))
        else:
            draw.rectangle(box, outline=(190, 180, 160))
    n_types = site.cfg.blocks.n_types
    for d, xy in enumerate(site.layout.depots):
        draw.rectangle([px(xy + (-0.5, 0.5)), px(xy + (0.5, -0.5))], fill=(150, 100, 60))
        if n_types > 1:
            stocked = sorted(set(st.block_type[site.layout.supply[d]].tolist()))
            for i, t in enumerate(stocked):
                draw.rectangle([px(xy + (-0.45 + 0.3 * i, -0.55)), px(xy + (-0.25 + 0.3 * i, -0.75))], fill=_type_colour(t))
        if site.scenario.deliveries.initial[d] < UNLIMITED:
            draw.text(px(xy + (-0.45, 0.4)), str(int(st.depot_stock[d])), fill=(255, 255, 255))
    for xy in site.layout.chargers:
        draw.rectangle([px(xy + (-0.5, 0.5)), px(xy + (0.5, -0.5))], fill=(250, 230, 90), outline=(120, 100, 0))
    r = site.cfg.robot.radius
    carriers = st.payload_limit >= st.block_mass.max()
    two_classes = not (carriers.all() and (st.max_speed == st.max_speed[0]).all())
    for i in range(site.n):
        p = st.pos[i]
        ring = 3 if two_classes and carriers[i] else 1
        draw.ellipse([px(p + (-r, r)), px(p + (r, -r))], fill=_STATUS_COLOURS[int(st.status[i])], outline=(0, 0, 0), width=ring)
        if st.carry[i]:
            c = r / 2
            draw.rectangle([px(p + (-c, c)), px(p + (c, -c))], fill=_type_colour(int(st.block_type[st.task[i]])))
        battery = st.battery[i] / st.battery_capacity[i]
        x0, y0 = px(p + (-r, -r - 0.15))
        draw.line([(x0, y0), (x0 + battery * 2 * r * scale, y0)], fill=(0, 150, 0), width=2)
    share = site.n_placed / site.n_blocks
    draw.rectangle([4, size + 6, size - 4, size + _BAR - 6], outline=(0, 0, 0), fill=(255, 255, 255))
    draw.rectangle([4, size + 6, 4 + share * (size - 8), size + _BAR - 6], fill=(60, 160, 80))
    draw.text((8, size + 8), f"t={site.time:6.1f}s  {site.n_placed}/{site.n_blocks} blocks, {n_layers} layers", fill=(0, 0, 0))
    _legend(draw, size, size + _BAR, n_types, two_classes)
    return np.asarray(img, dtype=np.uint8)


def _legend(draw: ImageDraw.ImageDraw, width: int, y: int, n_types: int, two_classes: bool) -> None:
    """Two legend rows: block types (darker = higher layer) and robot classes; status colours."""
    x = 6
    for t in range(n_types):
        draw.rectangle([x, y + 3, x + 10, y + 13], fill=_type_colour(t), outline=(30, 30, 30))
        draw.text((x + 13, y + 2), f"type {t}", fill=(0, 0, 0))
        x += 58
    if two_classes:
        draw.ellipse([x, y + 3, x + 10, y + 13], fill=(255, 255, 255), outline=(0, 0, 0), width=3)
        draw.text((x + 13, y + 2), "heavy carrier", fill=(0, 0, 0))
    x = 6
    for status, name in _LEGEND_STATUS:
        draw.ellipse([x, y + 19, x + 10, y + 29], fill=_STATUS_COLOURS[status], outline=(0, 0, 0))
        draw.text((x + 13, y + 18), name, fill=(0, 0, 0))
        x += max(width // len(_LEGEND_STATUS), 60)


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

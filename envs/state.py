"""Every array of a site's state, declared once: name, dtype, shape, unit and meaning.

A :class:`~arl.envs.store.SiteStore` allocates each field below as one ``(B, *shape)`` array for
its B sites; a :class:`SiteState` holds views of one site's row of all of them (a field of shape
``()`` is a 0-d view). Site logic writes these views in place (``a[...] = x``), never rebinds them
(the dataclass is frozen), so the vectorized physics, masks, offers and observations over the
store see every change. Shapes are named by :class:`Dims`. Fields marked ``reset=False`` are
parameters: set from the scenario when the store is built (``Scenario.parameters`` in
:mod:`arl.envs.scenario`) and kept across episodes; the others start every episode at their
``fill`` value before :meth:`Site.reset <arl.envs.site.Site.reset>` sets the rest. What a site keeps outside arrays (the pymunk world, paths, depot and charger queues, fault
schedule, random streams) is listed in :class:`~arl.envs.site.Site`.
"""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from .codes import Status

GLOBAL_HEAD = 5  # placed share, stability, remaining share, active share, elapsed share

Float = npt.NDArray[np.float64]
Int = npt.NDArray[np.int64]
Bool = npt.NDArray[np.bool_]


@dataclass(frozen=True)
class Dims:
    """Sizes of the named axes of a scenario's state arrays."""

    robots: int
    slots: int  # K candidate task slots per robot
    actions: int  # K + 3 (see codes.ActionLayout)
    blocks: int
    columns: int  # distinct (x, y) cells of the structure
    depots: int
    chargers: int
    poses: int  # placing poses around the structure
    bins: int  # per-layer progress bins (obs.n_layer_bins)
    broadcast: int  # GLOBAL_HEAD + bins: the global progress vector

    def shape(self, axes: tuple[str | int, ...]) -> tuple[int, ...]:
        """The concrete shape of a field's named axes (ints stay as they are)."""
        return tuple(getattr(self, a) if isinstance(a, str) else a for a in axes)


@dataclass(frozen=True)
class FieldSpec:
    """How one state field is declared (its dtype comes from the field's annotation)."""

    axes: tuple[str | int, ...]  # Dims names or fixed sizes; () for a per-site scalar
    unit: str
    doc: str
    fill: float = 0  # value at the start of every episode
    reset: bool = True  # False: a parameter set from the scenario and kept across episodes


def _spec(axes: tuple[str | int, ...], unit: str, doc: str, fill: float = 0, reset: bool = True) -> typing.Any:
    return field(metadata={"spec": FieldSpec(axes, unit, doc, fill, reset)})


R, K, A, BL = "robots", "slots", "actions", "blocks"


@dataclass(frozen=True, slots=True)
class SiteState:
    """Views of one site's row of every state array (see the module docstring)."""

    # ---------------------------------------------------------------- per robot: dynamics
    status: Int = _spec((R,), "code", "what the robot does (codes.Status)", fill=Status.IDLE)
    task: Int = _spec((R,), "block", "block it fetches, carries or places; -1 none", fill=-1)
    depot: Int = _spec((R,), "depot", "depot it drives to, queues at or picks from; -1 none", fill=-1)
    charger: Int = _spec((R,), "charger", "charger it drives to, queues at or charges at; -1 none", fill=-1)
    pose: Int = _spec((R,), "pose", "placing pose reserved for its task; -1 none", fill=-1)
    claim_lead: Float = _spec((R,), "s", "when it claimed its task: how much sooner it could reach the depot than any other up "
                              "robot able to lift the block (minus foresight.rival_leads; +inf when none could; 0 without a task)")
    timer_end: Float = _spec((R,), "s", "when its timed phase (pick, place, charge, wait) ends; inf none", fill=math.inf)
    battery: Float = _spec((R,), "J", "energy left in the battery")
    mass: Float = _spec((R,), "kg", "current mass, a carried block included")
    carry: Bool = _spec((R,), "-", "a block is on board")
    pos: Float = _spec((R, 2), "m", "position on the ground plane")
    vel: Float = _spec((R, 2), "m/s", "velocity")
    goal: Float = _spec((R, 2), "m", "where its current errand ends")
    goal_radius: Float = _spec((R,), "m", "distance to the goal that counts as arrived")
    waypoint: Float = _spec((R, 2), "m", "the waypoint it heads for now")
    waypoint_rest: Float = _spec((R,), "m", "path length from the waypoint to the goal")
    has_more: Bool = _spec((R,), "-", "waypoints are left after the current one")
    stall_time: Float = _spec((R,), "s", "time stalled since it last moved (triggers a side-step)")
    pose_stall: Float = _spec((R,), "s", "time stalled since it last moved (lets it place from near its pose)")
    errand_stall: Float = _spec((R,), "s", "time stalled on the current errand (it gives up after a while)")
    sidestep_until: Float = _spec((R,), "s", "it side-steps until this time", fill=-math.inf)
    side_sign: Float = _spec((R,), "-", "side it steps to: +1 left, -1 right")
    energy: Float = _spec((R, 3), "J", "energy used for motion, idling, lifting")
    phase_time: Float = _spec((R, 3), "s", "time spent working (on a task), idling (waiting), down")
    snapshot: Float = _spec((R, "broadcast"), "-", "the last global progress broadcast it heard")
    snapshot_time: Float = _spec((R,), "s", "when it heard that broadcast")
    offers: Int = _spec((R, K), "block", "candidate task per slot; -1 empty", fill=-1)
    offer_depot: Int = _spec((R, K), "depot", "depot to fetch each candidate from; -1 empty", fill=-1)
    offer_eta: Float = _spec((R, K), "s", "estimated completion time of each candidate")
    offer_valid: Bool = _spec((R, K), "-", "the battery covers the candidate and the way to a charger after it")
    offer_contention: Float = _spec((R, K), "robots", "working robots closer to each candidate's block")
    mask: Bool = _spec((R, A), "-", "legal actions, as the agents were last given them")
    # ---------------------------------------------------------------- per robot: parameters
    max_speed: Float = _spec((R,), "m/s", "speed limit", reset=False)
    max_accel: Float = _spec((R,), "m/s^2", "acceleration limit of the velocity controller", reset=False)
    battery_capacity: Float = _spec((R,), "J", "usable battery energy", reset=False)
    payload_limit: Float = _spec((R,), "kg", "heaviest block it can carry", reset=False)
    drive_efficiency: Float = _spec((R,), "-", "battery-to-wheel efficiency", reset=False)
    empty_mass: Float = _spec((R,), "kg", "mass without a block", reset=False)
    # ---------------------------------------------------------------- per block
    block_state: Int = _spec((BL,), "code", "task state (codes.BlockState)")
    block_owner: Int = _spec((BL,), "robot", "robot that claimed it; -1 none", fill=-1)
    block_type: Int = _spec((BL,), "code", "block type (0: the standard block)", reset=False)
    block_mass: Float = _spec((BL,), "kg", "block mass", reset=False)
    lift_energy: Float = _spec((BL,), "J", "battery energy to lift it from the ground into place", reset=False)
    # ---------------------------------------------------------------- per site
    column_top: Float = _spec(("columns",), "m", "height of each column's top placed block (0 none)")
    depot_load: Int = _spec(("depots",), "robots", "robots assigned to each depot")
    depot_stock: Int = _spec(("depots",), "blocks", "blocks in stock at each depot, those assigned robots will pick included")
    charger_load: Int = _spec(("chargers",), "robots", "robots assigned to each charger")
    pose_users: Int = _spec(("poses",), "robots", "robots that reserved each placing pose")
    bin_placed: Float = _spec(("bins",), "blocks", "placed blocks per layer bin")
    clock: Float = _spec((), "s", "simulated time since reset")
    time_limit: Float = _spec((), "s", "episode time limit", reset=False)
    placed: Int = _spec((), "blocks", "blocks placed")
    next_broadcast: Float = _spec((), "s", "time of the next global progress broadcast")
    next_fault: Float = _spec((), "s", "time of the next fault event; inf none", fill=math.inf)
    next_delivery: Float = _spec((), "s", "time of the next material delivery; inf none", fill=math.inf)
    stab_num: Float = _spec((), "bonds", "lateral bonds of placed blocks whose neighbour is placed, counted twice")
    stab_den: Float = _spec((), "bonds", "lateral bonds of placed blocks")
    conflicts: Int = _spec((), "count", "claims lost to another robot this episode")
    claims: Int = _spec((), "tasks", "tasks accepted this episode: claims won (a claim lost in a tie is a conflict)")
    lost_fault: Int = _spec((), "tasks", "accepted tasks dropped this episode because their robot went down (fault or empty battery)")
    lost_give_up: Int = _spec((), "tasks", "accepted tasks given back this episode after their robot stalled on them")
    invalid_actions: Int = _spec((), "count", "illegal actions replaced this episode")
    gave_up: Int = _spec((), "count", "errands given up after stalling this episode")


@dataclass(frozen=True)
class StateField:
    """One declared field, resolved: its name, dtype and declaration."""

    name: str
    dtype: type
    spec: FieldSpec


def _dtype(hint: typing.Any) -> type:
    """The scalar type of an ``NDArray[...]`` annotation."""
    return typing.get_args(typing.get_args(hint)[1])[0]


_HINTS = typing.get_type_hints(SiteState)
STATE_FIELDS: tuple[StateField, ...] = tuple(
    StateField(f.name, _dtype(_HINTS[f.name]), f.metadata["spec"]) for f in dataclasses.fields(SiteState)
)

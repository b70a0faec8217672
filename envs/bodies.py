"""Velocity commands into, and positions and velocities out of, the robots of B pymunk worlds.

pymunk.batch reads or writes every body of a space in one C iteration, in the space's native body
order. Calling it (and ``cpSpaceStep``) from Python once per site and substep cost about three
times the C work (argument structs, buffer wrapping, numpy copies per call). :class:`RobotWorlds`
instead holds one preallocated command and one state buffer per site, each the memory of a
``pmFloatArray`` that pymunk's batch iterators read or fill, and steps every world of a substep
in one compiled loop that calls the same C functions through their addresses: per site, velocity
commands in, ``cpSpaceStep``, positions and velocities out, exactly the calls and values of the
per-site code it replaced. :func:`arl.envs.kernels.substep` runs that loop itself, inside its
substep, so a substep without events never returns to Python; the loop also adds the wall time it
takes to ``RobotWorlds.seconds`` (the pymunk part of the simulation, which the env benchmark
reports), read with ``clock_gettime`` through its address as well. It relies on pymunk 7.4's internals (``Space._space``, the batch
structs and iterators of ``pymunk._chipmunk``), hence the pin ``pymunk>=7.4,<7.5``; bodies must not
be added to or removed from a space between :meth:`RobotBodies.refresh` and the next step.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pymunk
import pymunk.batch as pb
from llvmlite import ir
from numba.core import types
from numba.extending import intrinsic
from pymunk._chipmunk import ffi, lib

from .jit import njit


def _address(cdata: ffi.CData) -> int:
    return int(ffi.cast("uintptr_t", cdata))


_SPACE_STEP = _address(ffi.addressof(lib, "cpSpaceStep"))
_EACH_BODY = _address(ffi.addressof(lib, "cpSpaceEachBody"))
_SET = _address(ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched"))
_GET = _address(ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched"))
_CLOCK_GETTIME = ctypes.cast(ctypes.CDLL(None).clock_gettime, ctypes.c_void_p).value
_CLOCK_MONOTONIC = 1
_SLACK = 4  # spare floats per state buffer: pymunk grows (reallocates) a buffer that is nearly full


@intrinsic
def _space_step(typingctx, fn, space, h):  # noqa: ARG001 (numba's intrinsic signature)
    """``cpSpaceStep(space, h)`` through the function's address ``fn``."""
    sig = types.void(types.uint64, types.uint64, types.float64)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ir.DoubleType()])
        builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [builder.inttoptr(args[1], ptr), args[2]])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _each_body(typingctx, fn, space, func, data):  # noqa: ARG001
    """``cpSpaceEachBody(space, func, data)`` through the function's address ``fn``."""
    sig = types.void(types.uint64, types.uint64, types.uint64, types.uint64)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.VoidType(), [ptr, ptr, ptr])
        builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [builder.inttoptr(a, ptr) for a in args[1:]])
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def _clock(typingctx, fn, timespec):  # noqa: ARG001
    """``clock_gettime(CLOCK_MONOTONIC, timespec)`` through the function's address ``fn``."""
    sig = types.void(types.uint64, types.uint64)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        ptr = ir.IntType(8).as_pointer()
        fnty = ir.FunctionType(ir.IntType(32), [ir.IntType(32), ptr])
        builder.call(builder.inttoptr(args[0], fnty.as_pointer()), [ir.Constant(ir.IntType(32), _CLOCK_MONOTONIC),
                                                                    builder.inttoptr(args[1], ptr)])
        return context.get_dummy_value()

    return sig, codegen


# ``fns`` of :func:`step_worlds`: C function addresses, and where the clock writes its reading
STEP, EACH, SET, GET, CLOCK, TIMESPEC = range(6)


@njit
def _now(fns, timespec):
    _clock(fns[CLOCK], fns[TIMESPEC])
    return timespec[0] + 1e-9 * timespec[1]


@njit
def step_worlds(order, n_stepped, h, cmd, pos, vel, space, robot_of, n_native, commands, state, num, data, fns,
                timespec, seconds):
    """Step the worlds of the sites ``order[:n_stepped]``: each robot's commanded velocity into its
    body, ``cpSpaceStep`` by the site's ``h``, the robots' positions and velocities back; add the
    wall time taken to ``seconds[0]``. The arguments after ``vel`` are a :class:`RobotWorlds`'
    ``args``."""
    start = _now(fns, timespec)
    step_fn, each_fn, set_fn, get_fn = fns[STEP], fns[EACH], fns[SET], fns[GET]
    for i in range(n_stepped):
        b = order[i]
        for j in range(n_native[b]):
            r = robot_of[b, j]
            if r >= 0:
                commands[b, 2 * j] = cmd[b, r, 0]
                commands[b, 2 * j + 1] = cmd[b, r, 1]
        num[b, 0] = 0  # the setter reads the commands from the start of its buffer
        _each_body(each_fn, space[b], set_fn, data[b, 0])
        _space_step(step_fn, space[b], h[b])
        num[b, 1] = 0  # the getter fills its buffer from the start
        _each_body(each_fn, space[b], get_fn, data[b, 1])
        for j in range(n_native[b]):
            r = robot_of[b, j]
            if r >= 0:
                pos[b, r, 0] = state[b, 4 * j]
                pos[b, r, 1] = state[b, 4 * j + 1]
                vel[b, r, 0] = state[b, 4 * j + 2]
                vel[b, r, 1] = state[b, 4 * j + 3]
    seconds[0] += _now(fns, timespec) - start


class RobotWorlds:
    """The pymunk worlds of the ``n_sites`` sites of one store and the buffers pymunk's batch
    iterators read the robots' velocity commands from and write their positions and velocities
    to. Each site registers its world through a :class:`RobotBodies`."""

    def __init__(self, n_sites: int, n_robots: int) -> None:
        self.capacity = n_robots + 1  # bodies a world iterates: the robots and the static body
        self.space = np.zeros(n_sites, dtype=np.uint64)  # cpSpace * of each site (0: none yet)
        self.robot_of = np.full((n_sites, self.capacity), -1, dtype=np.int64)  # native body -> robot (-1: none)
        self.n_native = np.zeros(n_sites, dtype=np.int64)  # bodies each world iterates
        self._commands = np.zeros((n_sites, 2 * self.capacity))  # native order; the static body's stay 0
        self._state = np.zeros((n_sites, 4 * self.capacity + _SLACK))
        self._arrays = ffi.new("pmFloatArray[]", 2 * n_sites)  # per site: commands, state
        self._data = ffi.new("pmBatchedData[]", 2 * n_sites)
        for b in range(n_sites):
            for i, (buf, fields) in enumerate(((self._commands, pb.BodyFields.VELOCITY),
                                               (self._state, pb.BodyFields.POSITION | pb.BodyFields.VELOCITY))):
                arr = self._arrays[2 * b + i]
                arr.max = buf.shape[1]
                arr.arr = ffi.cast("cpFloat *", buf[b].ctypes.data)
                self._data[2 * b + i].floatArray = ffi.addressof(arr)
                self._data[2 * b + i].fields = fields.value
        fields = np.frombuffer(ffi.buffer(self._arrays), dtype=np.int32).reshape(n_sites, 2, 4)
        self._num = fields[:, :, 0]  # the arrays' ``num`` fields, written in place by the loop
        self._data_at = np.array([_address(ffi.addressof(self._data[i])) for i in range(2 * n_sites)],
                                 dtype=np.uint64).reshape(n_sites, 2)
        self._spaces: list[pymunk.Space | None] = [None] * n_sites  # keeps every registered world alive
        self._timespec = np.zeros(2, dtype=np.int64)  # tv_sec, tv_nsec
        self._seconds = np.zeros(1)
        fns = np.array([_SPACE_STEP, _EACH_BODY, _SET, _GET, _CLOCK_GETTIME, self._timespec.ctypes.data], dtype=np.uint64)
        self.args = (self.space, self.robot_of, self.n_native, self._commands, self._state, self._num, self._data_at,
                     fns, self._timespec, self._seconds)  # what step_worlds takes after the robots' arrays

    @property
    def seconds(self) -> float:
        """Wall seconds spent stepping these worlds so far (commands in, pymunk's step, state out)."""
        return float(self._seconds[0])

    def step(self, order: np.ndarray, n_stepped: int, h: np.ndarray, cmd: np.ndarray, pos: np.ndarray,
             vel: np.ndarray) -> None:
        """Command the robots' velocities ``cmd`` (B, n, 2) of the sites ``order[:n_stepped]``, step
        each one's world by its ``h`` seconds and write where its robots are and how fast they go
        into ``pos`` and ``vel`` (B, n, 2)."""
        step_worlds(order, n_stepped, h, cmd, pos, vel, *self.args)


class RobotBodies:
    """The robots' bodies of site ``row``'s world ``space``: ``bodies[r]`` is robot ``r``. Call
    :meth:`refresh` after adding or removing bodies (a failed robot leaves the space, a repaired
    one rejoins it)."""

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body], worlds: RobotWorlds, row: int) -> None:
        self.space, self.worlds, self.row = space, worlds, row
        self._robot_of_id = {body.id: r for r, body in enumerate(bodies)}
        worlds.space[row] = _address(space._space)
        worlds._spaces[row] = space
        self.refresh()

    def refresh(self) -> None:
        """Map the space's native body order (which changes when bodies leave or rejoin it) to
        robot indices."""
        buf = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, buf)
        ids = [int(i) for i in np.frombuffer(buf.int_buf(), dtype=np.uintp)]
        worlds = self.worlds
        if len(ids) > worlds.capacity:
            raise RuntimeError(f"site {self.row}: {len(ids)} bodies in its world, room for {worlds.capacity}")
        worlds.n_native[self.row] = len(ids)
        worlds._commands[self.row] = 0.0  # a slot the static body took over must not keep a robot's command
        worlds.robot_of[self.row] = -1
        worlds.robot_of[self.row, : len(ids)] = [self._robot_of_id.get(i, -1) for i in ids]

"""Velocity commands into, and positions and velocities out of, the robots of one pymunk space.

pymunk.batch reads or writes every body of a space in one C iteration, in the space's native body
order. Its Python functions allocate their argument struct on every call, and ``Space.step`` adds
bookkeeping for collision callbacks and for adds and removes made during a step, which this
simulator never does; together those wrappers cost about three times the C work of a substep
(about 4.3 µs against 1.4 µs for 10 robots and 100 blocks, measured on the dev machine).
:class:`RobotBodies` makes the same C calls with arguments allocated once. It relies on pymunk
7.4's internals (``Space._space``, ``Buffer._float_arr``, ``pymunk._chipmunk``), hence the pin
``pymunk>=7.4,<7.5``; bodies must not be added to or removed from the space between
:meth:`RobotBodies.refresh` and a :meth:`RobotBodies.step`.
"""

from __future__ import annotations

import numpy as np
import pymunk
import pymunk.batch as pb
from pymunk._chipmunk import ffi, lib

_SET = ffi.addressof(lib, "pmSpaceBodySetIteratorFuncBatched")
_GET = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
_FLOAT = ffi.sizeof("cpFloat")


def _batch_args(fields: pb.BodyFields, buffer: pb.Buffer) -> ffi.CData:
    data = ffi.new("pmBatchedData *")
    data.fields = fields.value
    data.floatArray = buffer._float_arr
    data.intArray = buffer._int_arr
    return data


class RobotBodies:
    """The robots' bodies of ``space``: ``bodies[r]`` is robot ``r``. Call :meth:`refresh` after
    adding or removing bodies (a failed robot leaves the space, a repaired one rejoins it)."""

    def __init__(self, space: pymunk.Space, bodies: list[pymunk.Body]) -> None:
        self.space = space
        self._cp_space = space._space
        self._robot_of_id = {body.id: r for r, body in enumerate(bodies)}
        self._get = pb.Buffer()
        self._get_args = _batch_args(pb.BodyFields.POSITION | pb.BodyFields.VELOCITY, self._get)
        self.refresh()

    def refresh(self) -> None:
        """Map the space's native body order (which changes when bodies leave or rejoin it) to
        robot indices, and size the command array to it."""
        buf = pb.Buffer()
        pb.get_space_bodies(self.space, pb.BodyFields.BODY_ID, buf)
        ids = [int(i) for i in np.frombuffer(buf.int_buf(), dtype=np.uintp)]
        rows = [k for k, i in enumerate(ids) if i in self._robot_of_id]
        robots = [self._robot_of_id[i] for i in ids if i in self._robot_of_id]
        if rows == robots == list(range(len(rows))):  # the usual order: basic slices, no gathers
            self.rows: slice | np.ndarray = slice(0, len(rows))
            self.robots: slice | np.ndarray = slice(0, len(rows))
        else:
            self.rows, self.robots = np.array(rows, dtype=np.int64), np.array(robots, dtype=np.int64)
        self._command = np.zeros((len(ids), 2))  # native order; includes the static body
        self._set = pb.Buffer()
        self._set.set_float_buf(self._command)  # pymunk reads the commands from this array
        self._set_args = _batch_args(pb.BodyFields.VELOCITY, self._set)

    def step(self, velocity: np.ndarray, h: float, pos: np.ndarray, vel: np.ndarray) -> None:
        """Command the robots' velocities ``velocity`` (n, 2), step the space by ``h`` seconds and
        write where the robots are and how fast they go into ``pos`` and ``vel`` (n, 2)."""
        self._command[self.rows] = velocity[self.robots]
        commands = self._set._float_arr
        count, commands.num = commands.num, 0  # the setter consumes the array from its start
        lib.cpSpaceEachBody(self._cp_space, _SET, self._set_args)
        commands.num = count
        lib.cpSpaceStep(self._cp_space, h)
        state = self._get._float_arr
        state.num = 0
        lib.cpSpaceEachBody(self._cp_space, _GET, self._get_args)
        native = np.frombuffer(ffi.buffer(state.arr, _FLOAT * state.num), dtype=np.float64).reshape(-1, 4)
        pos[self.robots] = native[self.rows, 0:2]
        vel[self.robots] = native[self.rows, 2:4]

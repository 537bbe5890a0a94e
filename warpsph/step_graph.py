"""A step recorded once and replayed: a CUDA graph on a GPU, one Warp graph per thread on the
CPU (warpsph.thread_graphs), while nothing forces a new recording."""

from __future__ import annotations

from typing import TYPE_CHECKING

import warp as wp

from . import thread_graphs

if TYPE_CHECKING:
    from .runner import Simulation


class CudaGraph:
    """A block of launches captured as a CUDA graph."""

    def __init__(self, device: str, block):
        with wp.ScopedCapture(device=device) as capture:
            block()  # recorded, not run
        self.graph = capture.graph

    def launch(self) -> None:
        wp.capture_launch(self.graph)


class StepGraph:
    """A step, the clock's advance and the step report recorded once and replayed while
    nothing forces a new recording (a grid that changed its cells or grew, a neighbour struct
    that was replaced): on CUDA as a CUDA graph; on the CPU as one graph per thread
    (warpsph.thread_graphs: no hand-off between threads within a step). A step that rebuilds
    the neighbour list is recorded too on the CPU, and replayed while the build's key
    (NeighbourSearch.build_key) stays the same; a build without a key (a list's first, a
    restart's), every step over the grid and, on CUDA, every build run eagerly."""

    def __init__(self, sim: Simulation):
        self.sim = sim
        self.graph = None
        self.struct = None  # the neighbour struct the graph was captured with
        self.build = None  # (build key, graph) of the last step that rebuilt the list (CPU)
        model = sim.model
        self.cuda = wp.get_device(model.device).is_cuda
        self.capture = ((lambda block: CudaGraph(model.device, block)) if self.cuda
                        else model.launch.capture)

    @staticmethod
    def wanted(sim: Simulation) -> bool:
        """Whether a run records its steps: on one rank (several exchange ghosts on the host
        within a step), and on several CPU threads only where their barriers can yield; not a scheme
        that reads results back within a step (``Scheme.graphable``)."""
        return sim.scheme.graphable and not sim.ranks.parallel and (wp.get_device(sim.model.device).is_cuda
                                           or sim.model.launch.threads == 1
                                           or thread_graphs.YIELDS)

    def invalidate(self) -> None:
        self.graph = self.build = None

    def eager(self) -> None:
        sim = self.sim
        sim.scheme.step(sim.particles)
        sim.report.advance()
        sim.report.reduce(sim.particles)

    def launch(self) -> None:
        neighbours = self.sim.scheme.neighbours
        if neighbours.stale:
            self.rebuilding(neighbours)
            return
        if self.graph is None or neighbours.struct is not self.struct:
            self.graph, self.struct = self.capture(self.eager), neighbours.struct
        self.graph.launch()

    def rebuilding(self, neighbours) -> None:
        """A step that rebuilds the list: replayed where a build of the same key was recorded;
        else run from Python, recorded (its build's host side runs as it records) and
        replayed once, kept if the build left its key as it found it."""
        key = None if self.cuda else neighbours.build_key(self.sim.particles)
        if key is None:
            self.eager()
            return
        if self.build is not None and self.build[0] == key:
            self.build[1].launch()
            neighbours.built()
            return
        graph = self.capture(self.eager)
        graph.launch()
        self.build = (key, graph) if neighbours.build_key(self.sim.particles) == key else None

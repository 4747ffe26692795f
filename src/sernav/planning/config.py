"""Typed settings of the planning stack: grid planner, path controller, stuck detection.

Every default is documented where it is declared; nothing else in :mod:`sernav.planning`
hides a tuning constant.
"""

from __future__ import annotations

from pydantic import Field

from sernav.config import StrictModel


class PlannerConfig(StrictModel):
    """Grid A* on the inflated obstacle map."""

    #: The planning grid is the map grid coarsened by this factor (2 -> 0.1 m cells at a
    #: 0.05 m map). A coarse cell is blocked when any of its fine cells is blocked
    #: (conservative), and unknown only when all of them are unknown. Conservative
    #: coarsening closes passages narrower than about two coarse cells (a door seen at 45
    #: deg): a query the coarse grid cannot answer is repeated on the map grid itself.
    downsample: int = Field(default=2, ge=1, le=8)
    #: Cost multiplier of unknown (never observed) cells; known free cells cost 1. Unknown
    #: space is traversable so that paths may lead into unexplored space, but a path through
    #: known free space is preferred. Must be >= 1 (keeps the octile heuristic admissible).
    unknown_cost: float = Field(default=2.0, ge=1.0)
    #: Free or unknown cells within ``clearance_m`` of a blocked cell cost this much more,
    #: so paths keep off the inflated obstacles where there is room (through the middle of
    #: a door, not along its jamb), which leaves the 30 deg / 0.25 m controller some slack.
    #: 1 disables it. Must be >= 1 (keeps the heuristic admissible).
    clearance_cost: float = Field(default=2.0, ge=1.0)
    #: See ``clearance_cost`` (m; rounded to whole coarse cells, at least one).
    clearance_m: float = Field(default=0.1, gt=0.0)
    #: Unknown cells farther than this (m, along rows and columns: a square around each known
    #: cell) from every explored cell are not traversable:
    #: paths may cross small unseen patches (under a table, a gap in the depth), never detour
    #: through the unseen space around the house. It also keeps searches small.
    unknown_band_m: float = Field(default=0.5, ge=0.0)
    #: Most A* node expansions per search on the coarse grid; a search that needs more
    #: returns no path. The fallback search on the map grid gets ``downsample**2`` times as
    #: many (the same area). A node budget (never a wall-clock budget) keeps results
    #: independent of the CPU.
    node_budget: int = Field(default=40_000, ge=1)
    #: A start inside a blocked cell (an agent brushing a wall) is moved to the nearest free
    #: cell within this radius (m).
    start_snap_radius_m: float = Field(default=0.5, ge=0.0)
    #: A goal without a free cell within its goal radius is moved to the nearest free cell
    #: within this radius (m) (goals on objects lie on obstacles).
    goal_snap_radius_m: float = Field(default=1.0, ge=0.0)
    #: The search region is the map's known area plus start and goal, grown by this margin (m)
    #: (at least ``unknown_band_m``: nothing beyond the band is traversable).
    region_margin_m: float = Field(default=1.0, ge=0.0)


class ControllerConfig(StrictModel):
    """Path -> discrete action (Habitat's MOVE_FORWARD 0.25 m, TURN_LEFT / TURN_RIGHT 30 deg)."""

    #: The controller steers towards the path point this far (m, along the path) beyond the
    #: path point nearest the agent.
    look_ahead_m: float = Field(default=0.5, gt=0.0)
    #: Turn when the heading error to the look-ahead point exceeds this (deg), else move
    #: forward. Half the 30 deg turn, so one turn never overshoots into the opposite turn.
    turn_threshold_deg: float = Field(default=15.0, gt=0.0, lt=180.0)
    #: The path is finished when the agent is this close (m) to its last point. At least half
    #: the 0.25 m forward step, so a straight approach always lands inside.
    goal_tolerance_m: float = Field(default=0.25, gt=0.0)


class StuckConfig(StrictModel):
    """When the agent is stuck, and how it gets out."""

    #: A MOVE_FORWARD that moved the agent less than this (m) was a collision (Habitat does
    #: not slide: a blocked move leaves the agent where it was).
    collision_displacement_m: float = Field(default=0.05, gt=0.0)
    #: This many consecutive collisions make the agent stuck.
    max_consecutive_collisions: int = Field(default=2, ge=1)
    #: The agent is stuck when its position stayed within ``min_progress_m`` over this many
    #: steps. Longer than the 12-turn initial spin, so a spin alone never triggers it.
    no_progress_steps: int = Field(default=24, ge=2)
    #: See ``no_progress_steps`` (m).
    min_progress_m: float = Field(default=0.2, gt=0.0)
    #: Recovery turns this many 30 deg steps away from the blocked side before moving.
    recovery_turns: int = Field(default=3, ge=1)
    #: ... then moves forward this many steps.
    recovery_forward_steps: int = Field(default=2, ge=0)
    #: A collision marks an obstacle disc of this radius (m) just in front of the agent.
    blocked_mark_radius_m: float = Field(default=0.1, gt=0.0)

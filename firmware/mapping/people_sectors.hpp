// The tracked people in the policy's five sectors. With LocalMapConfig::track_people the
// people are kept out of the static grid (a walker would leave a trail of occupied cells
// there), so the sectors the policy sees are the grid's plus the people where the tracker
// holds them now, also those who left the camera's view (they coast, docs/person-tracker.md).
//
// A person is a disc of the tracker's person_radius_m at its track's position: its range is the
// distance from the axle centre to the disc's near edge (never below 0), and it counts in
// every sector its disc overlaps in bearing (the grid's cells count in the one sector of
// their centre; a person is larger than a cell). Walking tracks only (Track::walking:
// confirmed, at least min_speed_mps fast): the local map leaves new and standing people in
// the grid.
//
// The motion state (control/state_builder.hpp) adds, per sector, the fastest closing speed of
// the walking people in it: the component of a track's velocity toward the robot's axle
// centre, in the odometry frame (the person's own motion; the robot's is the action's). A
// person walking away, across at constant range or standing still closes at 0.
//
// Frames and units: the odometry frame, metres, radians, m/s (the grid's sector edges, sector
// 0 left). No allocation.
#pragma once

#include <array>

#include "firmware/mapping/occupancy_grid.hpp"
#include "firmware/mapping/person_tracker.hpp"

namespace parallax::mapping {

// `sectors` with the people of `tracker` seen from `robot` (edges and range as the grid's
// `cfg`). A pose or a track that is not finite adds nothing.
void add_people_to_sectors(SectorRanges& sectors, const PersonTracker& tracker,
                           const GridPose& robot, const GridConfig& cfg,
                           double min_speed_mps = 0.0);

// Per sector, the fastest closing speed (m/s, ≥ 0; 0 with no walker there) of the walking
// people of `tracker` seen from `robot`, with the same sectors and range as the grid's `cfg`.
void people_closing_speeds(std::array<double, kGridSectors>& closing_mps,
                           const PersonTracker& tracker, const GridPose& robot,
                           const GridConfig& cfg, double min_speed_mps = 0.0);

}  // namespace parallax::mapping

// The emulated motor controllers' non-volatile SecOC state (firmware/can/SECOC.md, "Trips
// and synchronisation"): the freshness value of the last sync each controller (left, right)
// accepted, kept in a file across simulator runs so that a restarted simulator's
// controllers refuse every sync (and so every command) recorded before the restart.
//
// File: one line "LEFT RIGHT" (decimal), mode 0600, replaced through a temporary file and
// a rename (not fsynced: it has to survive the simulator's death, not the host's).
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace parallax::sim {

using SecOcState = std::array<std::uint64_t, 2>;  // left, right; 0: nothing kept

// A missing file is all zeros (true). False, with `error`, for an unreadable or malformed
// file, a symlink, or one that group or others may access.
bool load_secoc_state(const std::string& path, SecOcState& out, std::string& error);
bool store_secoc_state(const std::string& path, const SecOcState& state, std::string& error);

}  // namespace parallax::sim

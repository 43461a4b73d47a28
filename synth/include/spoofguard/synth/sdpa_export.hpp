#pragma once
// The margin problem (margin_problem.hpp) in SDPA sparse format (.dat-s; the writer is verify's,
// spoofguard/verify/sdpa_writer.hpp), the input of CSDP, SDPA, DSDP and MOSEK, so that any SDP
// solver can cross-check synth (docs/synth.md, "--export-sdpa").
//
// SDPA's standard form: minimize c^T y subject to sum_{i=1}^{mDIM} y_i F_i - F_0 >= 0 (blockwise
// positive semidefinite). The mapping, with N = problem.size(), p = problem.p(), F^M_i =
// problem.lmi_direction(i) (so M(x) = M(0) + sum_i x_i F^M_i), E_i = dK/dx_i and I identities:
//
//   y = (x, t):  y_1 .. y_N = x (K's upper triangle row by row, L row-major, then epsilon1 and
//                epsilon2 when free: MarginProblem's order), y_{N+1} = t; mDIM = N + 1.
//   c = -e_{N+1}: minimizing -t maximizes t, so the optimal t is minus the optimal objective
//                (CSDP's "Dual objective value"; CSDP's y is y here).
//   block 1 (3p x 3p):   -(M(x) + t I)     F_i = -F^M_i,  F_{N+1} = -I,  F_0 = M(0)
//   block 2 (p x p):      K(x) - k_min I   F_i = E_i,     F_{N+1} = 0,   F_0 = k_min I
//   block 3 (p x p):      k_max I - K(x)   F_i = -E_i,    F_{N+1} = 0,   F_0 = -k_max I
//   block 4 (diagonal, 2 per free multiplier e, only when one is free; epsilon1 first):
//                         e - multiplier_min   (F_e = +1, F_0 = multiplier_min)
//                         multiplier_max - e   (F_e = -1, F_0 = -multiplier_max)
//
// M(0) is (27) at K = 0, L = 0, free multipliers 0 (a free nu is 0, fixed ones as given): the part
// of M that does not depend on x. Entries: 1-based "matrix block row column value", upper triangle
// only (row <= column), only nonzero values, 17 significant digits (round-trips every double).
#include <filesystem>
#include <string>

#include "spoofguard/synth/margin_problem.hpp"
#include "spoofguard/verify/sdpa_writer.hpp"

namespace spoofguard::synth {

/// The margin problem as SDPA sparse text. `comment` (may be empty or span several lines) goes
/// first, each line prefixed by "* " (SDPA comment lines start with '"' or '*'), followed by
/// comment lines that describe the mapping above for this problem (sizes, variable ranges,
/// normalization).
std::string sdpa_text(const MarginProblem& problem, const std::string& comment);

/// The key of the common::InputError write_sdpa throws (a tool translates it to its flag).
inline constexpr const char* kSdpaFileKey = verify::kSdpaFileKey;

/// Writes sdpa_text(problem, comment) to `file` atomically (a temporary file beside it, then
/// rename(2); common::StagedFile). Throws common::InputError naming the file and kSdpaFileKey
/// when the directory is not writable.
void write_sdpa(const MarginProblem& problem, const std::filesystem::path& file, const std::string& comment);

}  // namespace spoofguard::synth

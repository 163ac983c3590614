#pragma once
/// \file export.hpp
/// The export formats, over the ledger's read API: XDMF for ParaView, a
/// LAMMPS dump for OVITO, the POV-Ray scene of `jamlab render`; and
/// `jamlab export`, one step of a ledger in one of them.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "experiments/config.hpp"
#include "experiments/render.hpp"
#include "ledger/ledger.hpp"

namespace jamlab::experiments::exporting {

/// The box of a LAMMPS dump: bounds per axis and whether it is periodic.
struct DumpBox {
  std::array<double, 3> lo{0, 0, 0};           ///< lower bounds [m]
  std::array<double, 3> hi{0, 0, 0};           ///< upper bounds [m]
  std::array<bool, 3> periodic{false, false, false};  ///< periodic axes ("pp", else "ff")
};

/// The box of a state: the container's extent (cylinder: ±radius in x and y;
/// periodic box: its edges, from the ledger's Box when recorded), from the
/// floor z = 0 up to the packing top (highest z + R).
DumpBox dump_box(const core::GrainState& s, const Config& c, const ledger::Box& ledger_box);

/// The columns of every dump, in order (OVITO maps these names itself).
inline constexpr const char* kDumpColumns =
    "id type x y z radius vx vy vz quatw quati quatj quatk shapex shapey shapez roundness1 roundness2";

/// A LAMMPS text dump (one frame, `ITEM: ATOMS` with kDumpColumns) of a
/// state: every number with %.17g, so it reads back bit for bit. type is 1;
/// quat* is the orientation (w, x, y, z); shape* is 0 0 0 for a sphere
/// (OVITO then draws a sphere of `radius`) and the full lengths along the
/// body axes (LAMMPS's convention, twice the semi-axes) for other shapes;
/// roundness1 and roundness2 are the superquadric roundness 2/m of both
/// exponents (1 1 for spheres and ellipsoids; OVITO's Superquadric Roundness).
std::string lammps_dump(const core::GrainState& s, const std::vector<render::GrainShape>& shapes,
                        std::int64_t timestep, const DumpBox& box);

/// Write an XDMF 2 file `out` (its folder must exist) for steps first..last
/// so ParaView's Xdmf reader opens the step files directly: points at
/// particles/grains/position with radius, orientation, velocity, angular
/// velocity, id, and contact number / displacement where stored. Paths in it
/// are relative to `out`'s folder. Throws std::invalid_argument for a range
/// the ledger does not hold.
void write_xdmf(const ledger::Ledger& led, const std::filesystem::path& out, std::int64_t first, std::int64_t last);

/// The export formats.
enum class Format { Xdmf, LammpsDump, Pov };
/// Parse "xdmf", "lammps-dump" or "pov"; throws std::invalid_argument otherwise.
Format parse_format(const std::string& s);

/// Write step k of `led` as `format` to `out` (its folder must exist); the
/// POV-Ray scene uses the render options `o`.
void export_step(const ledger::Ledger& led, std::int64_t k, const Setup& s, Format format,
                 const std::filesystem::path& out, const render::RenderOptions& o);

}  // namespace jamlab::experiments::exporting

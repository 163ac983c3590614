#include "ledger/provenance.hpp"

#include <omp.h>
#include <xxhash.h>

#include <nlohmann/json.hpp>

#include "ledger/fs_util.hpp"
#include "ledger/h5_util.hpp"
#include "ledger/testing_hooks.hpp"
#include "ledger_build_info.hpp"
#include "ledger_git_revision.hpp"

namespace jamlab::ledger {

std::string Provenance::code_revision() {
  if (const char* o = testing::code_revision_override()) return o;
  return JAMLAB_GIT_DESCRIBE;
}

std::string Provenance::build_fingerprint() {
  return std::string(JAMLAB_CXX_COMPILER_ID " " JAMLAB_CXX_COMPILER_VERSION " ") + JAMLAB_BUILD_TYPE + " [" +
         JAMLAB_BUILD_FLAGS + "]";
}

Provenance Provenance::current(int threads) {
  h5::init();
  Provenance p;
  p.jamlab_version = JAMLAB_VERSION_STRING;
  p.git_describe = JAMLAB_GIT_DESCRIBE;
  p.git_dirty = JAMLAB_GIT_DIRTY != 0;
  p.compiler = JAMLAB_CXX_COMPILER_ID " " JAMLAB_CXX_COMPILER_VERSION;
  p.build_type = JAMLAB_BUILD_TYPE;
  p.compiler_flags = JAMLAB_BUILD_FLAGS;
  p.hdf5_version = h5::library_version();
  p.eigen_version = JAMLAB_EIGEN_VERSION;
  const unsigned x = XXH_versionNumber();
  p.xxhash_version = std::to_string(x / 10000) + "." + std::to_string(x / 100 % 100) + "." + std::to_string(x % 100);
  p.json_version = std::to_string(NLOHMANN_JSON_VERSION_MAJOR) + "." + std::to_string(NLOHMANN_JSON_VERSION_MINOR) +
                   "." + std::to_string(NLOHMANN_JSON_VERSION_PATCH);
  p.host = fs::host_name();
  p.user = fs::user_name();
  p.threads = threads > 0 ? threads : omp_get_max_threads();
  return p;
}

}  // namespace jamlab::ledger

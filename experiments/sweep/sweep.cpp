// Sweep specs and folders: expansion into tasks, sweep.json, per-task status and lock.
#include "experiments/sweep/sweep.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <xxhash.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include "experiments/config.hpp"
#include "ledger/fs_util.hpp"

namespace jamlab::experiments::sweep {

namespace {

using ojson = nlohmann::ordered_json;

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw SpecError("cannot read " + p.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Write `text` to `p` atomically: a sibling temporary, fsync, rename.
void write_atomic(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw SpecError("cannot write " + tmp.string() + ": " + std::strerror(errno));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw SpecError("cannot write " + tmp.string() + ": " + std::strerror(errno));
    }
    done += static_cast<std::size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  if (std::rename(tmp.c_str(), p.c_str()) != 0)
    throw SpecError("cannot rename " + tmp.string() + " to " + p.string() + ": " + std::strerror(errno));
}

std::string hash_hex(const std::string& text) {
  const XXH128_hash_t h = XXH3_128bits(text.data(), text.size());
  char buf[33];
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(h.high64),
                static_cast<unsigned long long>(h.low64));
  return buf;
}

/// Set dotted `key` in `cfg` to `value`, creating objects on the way; a
/// component that is a non-object value in the config is refused.
void set_key(nlohmann::json& cfg, const std::string& key, const nlohmann::json& value, const std::string& where) {
  nlohmann::json* at = &cfg;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = key.find('.', from);
    const std::string part = key.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (part.empty()) throw SpecError(where + ": key \"" + key + "\" has an empty component");
    if (!at->is_object())
      throw SpecError(where + ": key \"" + key + "\": \"" + key.substr(0, from - 1) +
                      "\" is a value in the config, not an object");
    if (dot == std::string::npos) {
      (*at)[part] = value;
      return;
    }
    at = &(*at)[part];
    if (at->is_null()) *at = nlohmann::json::object();
    from = dot + 1;
  }
}

/// A short form of a value for a task id: JSON text with only [A-Za-z0-9.+-] kept.
std::string id_part(const nlohmann::json& v) {
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  for (char& ch : s)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '+' || ch == '-')) ch = '-';
  return s;
}

std::string short_name(const std::string& key, const std::vector<std::string>& all) {
  const auto last = [](const std::string& k) { return k.substr(k.rfind('.') + 1); };
  int same = 0;
  for (const auto& k : all) same += last(k) == last(key);
  return same > 1 ? key : last(key);
}

/// Apply one key of a grid point or protocol: the aspect-ratio helper or a config key.
void apply(nlohmann::json& cfg, const std::string& key, const nlohmann::json& value, double diameter,
           const std::string& where) {
  if (key == kAspectRatioKey) {
    if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() <= 0)
      throw SpecError(where + ": " + key + " must be a number > 0, got " + value.dump());
    set_key(cfg, "grains.shape", "superellipsoid", where);
    set_key(cfg, "grains.semi_axes", spheroid_semi_axes(value.get<double>(), diameter), where);
    return;
  }
  if (key == "seed") throw SpecError(where + ": set seeds with the spec's \"seeds\" list, not as a key");
  set_key(cfg, key, value, where);
}

}  // namespace

std::vector<double> spheroid_semi_axes(double alpha, double d) {
  const double r = d / 2;
  const double a = r / std::cbrt(alpha);
  const double c = r * std::cbrt(alpha) * std::cbrt(alpha);
  return {a, a, c};
}

std::vector<Task> expand(const std::string& spec_text, const fs::path& spec_dir) {
  ojson spec;
  try {
    spec = ojson::parse(spec_text);
  } catch (const std::exception& e) {
    std::string what = e.what();
    throw SpecError("spec is not valid JSON: " + what);
  }
  if (!spec.is_object()) throw SpecError("spec must be a JSON object with \"base\" and \"grid\"");
  static const std::set<std::string> known{"base", "grid", "protocols", "seeds", "equivalent_diameter", "description"};
  for (const auto& [k, v] : spec.items())
    if (!known.count(k))
      throw SpecError("spec: unknown key \"" + k +
                      "\" (known: base, grid, protocols, seeds, equivalent_diameter, description)");
  if (!spec.contains("base")) throw SpecError("spec: \"base\" (a config object or a config file path) is missing");

  // The base config, validated alone first so its errors are not blamed on a task.
  nlohmann::json base;
  if (spec["base"].is_string()) {
    fs::path p = spec["base"].get<std::string>();
    if (p.is_relative()) p = spec_dir / p;
    base = nlohmann::json::parse(read_file(p), nullptr, false);
    if (base.is_discarded()) throw SpecError("spec: base " + p.string() + " is not valid JSON");
  } else if (spec["base"].is_object()) {
    base = nlohmann::json::parse(spec["base"].dump());
  } else {
    throw SpecError("spec: \"base\" must be a config object or a config file path");
  }
  Config base_cfg;
  try {
    base_cfg = parse_config(base.dump());
  } catch (const ConfigError& e) {
    throw SpecError(std::string("spec: base: ") + e.what());
  }

  double diameter = 2 * equal_volume_radius(base_cfg.grains);
  if (spec.contains("equivalent_diameter")) {
    const auto& d = spec["equivalent_diameter"];
    if (!d.is_number() || !std::isfinite(d.get<double>()) || d.get<double>() <= 0)
      throw SpecError("spec: equivalent_diameter must be a number > 0 [m], got " + d.dump());
    diameter = d.get<double>();
  }

  // The grid: every key a non-empty list of distinct values.
  std::vector<std::string> keys;
  std::vector<std::vector<nlohmann::json>> values;
  if (spec.contains("grid")) {
    if (!spec["grid"].is_object()) throw SpecError("spec: \"grid\" must be an object of key: [values]");
    for (const auto& [k, v] : spec["grid"].items()) {
      if (!v.is_array() || v.empty())
        throw SpecError("spec: grid key \"" + k + "\" must be a non-empty list of values, got " + v.dump());
      std::vector<nlohmann::json> vs;
      std::set<std::string> seen;
      for (const auto& x : v) {
        if (!seen.insert(x.dump()).second) throw SpecError("spec: grid key \"" + k + "\" lists " + x.dump() + " twice");
        vs.push_back(nlohmann::json::parse(x.dump()));
      }
      keys.push_back(k);
      values.push_back(std::move(vs));
    }
  }
  const auto has = [&](const std::string& k) {
    for (const auto& x : keys)
      if (x == k) return true;
    return false;
  };
  if (has(kAspectRatioKey) && (has("grains.semi_axes") || has("grains.shape")))
    throw SpecError(std::string("spec: grid sets both ") + kAspectRatioKey +
                    " and grains.semi_axes/grains.shape; the helper sets both");

  // Protocols: name -> {key: value}; none is one protocol "default".
  std::vector<std::pair<std::string, ojson>> protocols;
  if (spec.contains("protocols")) {
    if (!spec["protocols"].is_object() || spec["protocols"].empty())
      throw SpecError("spec: \"protocols\" must be a non-empty object of name: {key: value}");
    for (const auto& [name, keys_of] : spec["protocols"].items()) {
      bool ok = !name.empty();
      for (char ch : name) ok = ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-');
      if (!ok) throw SpecError("spec: protocol name \"" + name + "\" must be letters, digits and '-'");
      if (!keys_of.is_object()) throw SpecError("spec: protocol \"" + name + "\" must be an object of key: value");
      for (const auto& [k, v] : keys_of.items())
        if (has(k)) throw SpecError("spec: protocol \"" + name + "\" sets \"" + k + "\", which the grid also sets");
      protocols.emplace_back(name, keys_of);
    }
  } else {
    protocols.emplace_back("default", ojson::object());
  }

  std::vector<std::uint64_t> seeds{base_cfg.seed};
  if (spec.contains("seeds")) {
    const auto& s = spec["seeds"];
    if (!s.is_array() || s.empty()) throw SpecError("spec: \"seeds\" must be a non-empty list of integers >= 0");
    seeds.clear();
    std::set<std::uint64_t> seen;
    for (const auto& x : s) {
      if (!x.is_number_unsigned()) throw SpecError("spec: seed " + x.dump() + " is not an integer >= 0");
      if (!seen.insert(x.get<std::uint64_t>()).second) throw SpecError("spec: seed " + x.dump() + " is listed twice");
      seeds.push_back(x.get<std::uint64_t>());
    }
  }

  std::size_t points = 1;
  for (const auto& v : values) {
    points *= v.size();
    if (points > 1000000) throw SpecError("spec: the grid has more than 10^6 points");
  }

  std::vector<Task> tasks;
  std::set<std::string> ids;
  for (const auto& [pname, pkeys] : protocols) {
    for (std::size_t p = 0; p < points; ++p) {
      // The grid point: the first key varies slowest.
      std::vector<std::size_t> at(keys.size());
      std::size_t rest = p;
      for (std::size_t i = keys.size(); i-- > 0;) {
        at[i] = rest % values[i].size();
        rest /= values[i].size();
      }
      for (const std::uint64_t seed : seeds) {
        Task t;
        t.protocol = pname;
        t.seed = seed;
        t.id = pname;
        for (std::size_t i = 0; i < keys.size(); ++i) {
          t.values[keys[i]] = values[i][at[i]];
          t.id += "_" + short_name(keys[i], keys) + "=" + id_part(values[i][at[i]]);
        }
        t.id += "_s" + std::to_string(seed);
        const std::string where = "spec: task " + t.id;
        nlohmann::json cfg = base;
        for (const auto& [k, v] : pkeys.items()) apply(cfg, k, nlohmann::json::parse(v.dump()), diameter, where);
        for (std::size_t i = 0; i < keys.size(); ++i) apply(cfg, keys[i], values[i][at[i]], diameter, where);
        cfg["seed"] = seed;
        try {
          t.config = to_json(parse_config(cfg.dump()));
        } catch (const ConfigError& e) {
          throw SpecError(where + ": " + e.what());
        }
        if (!ids.insert(t.id).second) throw SpecError(where + ": two grid points give this same id");
        t.config_hash = hash_hex(t.config);
        t.index = static_cast<std::int64_t>(tasks.size());
        tasks.push_back(std::move(t));
      }
    }
  }
  return tasks;
}

fs::path task_folder(const fs::path& dir, const std::string& id) { return dir / "tasks" / id; }
fs::path task_ledger(const fs::path& dir, const std::string& id) { return task_folder(dir, id) / "ledger"; }

bool write_plan(const fs::path& dir, const std::string& spec_text, const std::vector<Task>& tasks) {
  std::error_code ec;
  if (fs::exists(dir / "sweep.json")) {
    const auto old = read_plan(dir);
    bool same = old.size() == tasks.size();
    for (std::size_t i = 0; same && i < tasks.size(); ++i)
      same = old[i].id == tasks[i].id && old[i].config_hash == tasks[i].config_hash;
    if (!same)
      throw SpecError(dir.string() + " already holds a different sweep (" + std::to_string(old.size()) +
                      " tasks); plan into a new folder");
    return false;
  }
  if (fs::exists(dir) && !fs::is_directory(dir)) throw SpecError("--out " + dir.string() + " is a file, not a folder");
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw SpecError("--out " + dir.string() + " exists and is not an empty folder (nor a sweep)");
  if (!fs::is_directory(fs::absolute(dir).parent_path()))
    throw SpecError("cannot create " + dir.string() + ": folder " + fs::absolute(dir).parent_path().string() +
                    " does not exist");
  fs::create_directories(dir / "tasks", ec);
  if (ec) throw SpecError("cannot create " + (dir / "tasks").string() + ": " + ec.message());
  ojson out;
  out["format"] = "jamlab-sweep 1";
  out["spec"] = ojson::parse(spec_text);
  out["tasks"] = ojson::array();
  for (const auto& t : tasks) {
    fs::create_directories(task_folder(dir, t.id), ec);
    if (ec) throw SpecError("cannot create " + task_folder(dir, t.id).string() + ": " + ec.message());
    write_atomic(task_folder(dir, t.id) / "config.json", t.config + "\n");
    ojson j;
    j["index"] = t.index;
    j["id"] = t.id;
    j["protocol"] = t.protocol;
    j["seed"] = t.seed;
    j["values"] = t.values;
    j["config_hash"] = t.config_hash;
    j["config"] = ojson::parse(t.config);
    out["tasks"].push_back(std::move(j));
  }
  // sweep.json last: a folder with it is a complete plan.
  write_atomic(dir / "sweep.json", out.dump(1) + "\n");
  return true;
}

std::vector<Task> read_plan(const fs::path& dir) {
  const fs::path p = dir / "sweep.json";
  if (!fs::exists(p)) throw SpecError(dir.string() + " is not a sweep (no sweep.json; see `jamlab sweep plan`)");
  const auto j = ojson::parse(read_file(p), nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("format", "") != "jamlab-sweep 1" || !j.contains("tasks") ||
      !j["tasks"].is_array())
    throw SpecError(p.string() + " is not a jamlab sweep plan (format \"jamlab-sweep 1\")");
  std::vector<Task> tasks;
  try {
    for (const auto& x : j["tasks"]) {
      Task t;
      t.index = x.at("index").get<std::int64_t>();
      t.id = x.at("id").get<std::string>();
      t.protocol = x.at("protocol").get<std::string>();
      t.seed = x.at("seed").get<std::uint64_t>();
      t.values = x.at("values");
      t.config_hash = x.at("config_hash").get<std::string>();
      // As a ledger's stored config: a key jamlab gained after the plan was
      // written reads as the code that wrote it ran, for every task alike.
      t.config = to_json(parse_stored_config(x.at("config").dump()));
      tasks.push_back(std::move(t));
    }
  } catch (const std::exception& e) {
    throw SpecError(p.string() + " is damaged: " + e.what());
  }
  return tasks;
}

TaskStatus read_status(const fs::path& dir, const std::string& id) {
  TaskStatus s;
  std::ifstream in(task_folder(dir, id) / "status.json");
  if (!in) return s;
  std::ostringstream text;
  text << in.rdbuf();
  const auto j = nlohmann::json::parse(text.str(), nullptr, false);
  if (!j.is_object()) return s;
  s.state = j.value("state", "");
  s.attempts = j.value("attempts", std::int64_t{0});
  s.exit_code = j.value("exit_code", -1);
  s.updated = j.value("updated", "");
  s.host = j.value("host", "");
  return s;
}

void write_status(const fs::path& dir, const std::string& id, const TaskStatus& s) {
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  nlohmann::ordered_json j{{"state", s.state},       {"attempts", s.attempts}, {"exit_code", s.exit_code},
                           {"updated", ledger::fs::utc_now()},   {"host", host},           {"pid", ::getpid()}};
  write_atomic(task_folder(dir, id) / "status.json", j.dump() + "\n");
}

TaskLock::TaskLock(const fs::path& dir, const std::string& id) {
  const fs::path p = task_folder(dir, id) / "task.lock";
  const int fd = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return;
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return;
  }
  fd_ = fd;
}

TaskLock::~TaskLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

TaskView view_task(const fs::path& dir, const std::string& id) {
  TaskView v;
  v.status = read_status(dir, id);
  {
    const TaskLock probe(dir, id);
    if (!probe.held()) {
      v.state = "running";
      v.detail = "attempt " + std::to_string(v.status.attempts) + (v.status.host.empty() ? "" : " on " + v.status.host);
      return v;
    }
  }
  if (v.status.state == "done") {
    v.state = "done";
  } else if (v.status.state == "failed") {
    v.state = "failed";
    v.detail = "exit " + std::to_string(v.status.exit_code) + " after " + std::to_string(v.status.attempts) +
               " attempt(s)";
  } else if (v.status.state == "running") {
    v.state = "failed";
    v.detail = "killed or lost during attempt " + std::to_string(v.status.attempts) + "; a rerun resumes it";
  } else {
    v.state = "pending";
  }
  return v;
}

const Task& find_task(const std::vector<Task>& tasks, const std::string& key) {
  for (const auto& t : tasks)
    if (t.id == key) return t;
  if (!key.empty() && key.find_first_not_of("0123456789") == std::string::npos && key.size() < 12) {
    const long long i = std::stoll(key);
    if (i >= 0 && i < static_cast<long long>(tasks.size())) return tasks[static_cast<std::size_t>(i)];
  }
  throw SpecError("no task \"" + key + "\" in this sweep (ids and indices 0.." + std::to_string(tasks.size() - 1) +
                  ": `jamlab sweep status DIR`)");
}

std::string array_ranges(const std::vector<std::int64_t>& indices) {
  std::string out;
  for (std::size_t i = 0; i < indices.size();) {
    std::size_t j = i;
    while (j + 1 < indices.size() && indices[j + 1] == indices[j] + 1) ++j;
    if (!out.empty()) out += ",";
    out += std::to_string(indices[i]);
    if (j > i) out += "-" + std::to_string(indices[j]);
    i = j + 1;
  }
  return out;
}

std::string slurm_script(const fs::path& dir, const std::vector<Task>& tasks, const std::vector<std::int64_t>& indices,
                         const SlurmOptions& o, const std::string& jamlab) {
  const std::string d = fs::absolute(dir).lexically_normal().string();
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `jamlab sweep slurm`: one array index per task of " << d << "/sweep.json.\n"
    << "# Submit with `sbatch " << d << "/sweep.sbatch`; resubmitting it is safe: complete\n"
    << "# ledgers are skipped, interrupted ones resume bit-exactly (`jamlab sweep status " << d << "`).\n"
    << "#SBATCH --job-name=" << o.job_name << "\n"
    << "#SBATCH --array=" << array_ranges(indices);
  if (o.max_parallel > 0) s << "%" << o.max_parallel;
  s << "\n"
    << "#SBATCH --cpus-per-task=" << o.cpus << "\n"
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --time=" << o.time << "\n";
  if (!o.partition.empty()) s << "#SBATCH --partition=" << o.partition << "\n";
  s << "#SBATCH --output=" << d << "/slurm/%A_%a.out\n"
    << "set -u\n"
    << "ids=(\n";
  for (const auto& t : tasks) s << "  '" << t.id << "'\n";
  s << ")\n"
    << "export OMP_NUM_THREADS=" << o.cpus << "\n"
    << "exec " << jamlab << " sweep task " << d << " \"${ids[$SLURM_ARRAY_TASK_ID]}\" --threads " << o.cpus << "\n";
  return s.str();
}

}  // namespace jamlab::experiments::sweep

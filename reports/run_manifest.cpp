#include "reports/run_manifest.h"

#include <fmt/format.h>

#include <functional>

#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

bool folder_name(const std::string& s) { return !s.empty() && s != ".." && s != "." && s.find('/') == std::string::npos; }

}  // namespace

std::string RunManifest::cpu_name() const {
  const json* cpu = machine.is_object() && machine.contains("cpu") ? &machine["cpu"] : nullptr;
  if (cpu && cpu->contains("model_name") && (*cpu)["model_name"].is_string()) return (*cpu)["model_name"];
  return "unknown CPU";
}

std::string RunManifest::cpu_label() const {
  if (machine.is_object() && machine.contains("cpu") && machine["cpu"].is_object() && machine["cpu"].contains("midr")) {
    const json& midr = machine["cpu"]["midr"];
    if (midr.is_object() && midr.contains("code") && midr["code"].is_string())
      return fmt::format("{} ({})", cpu_name(), midr["code"].get<std::string>());
  }
  return cpu_name();
}

std::string RunManifest::cpu_key() const {
  const json cpu = machine.is_object() && machine.contains("cpu") ? machine["cpu"] : json::object();
  auto str = [&](const char* key) { return cpu.contains(key) ? cpu[key].dump() : std::string("null"); };
  return fmt::format("{}|{}|{}|{}|{}{}", str("vendor"), str("family"), str("model"), str("stepping"), str("model_name"),
                     // aarch64: the MIDR (implementer/part and rNpM) names the CPU type where family/model/stepping are absent.
                     cpu.contains("midr") && cpu["midr"].is_object()
                         ? fmt::format("|{}", cpu["midr"].value("code", std::string()))
                         : std::string());
}

std::vector<std::string> RunManifest::clips() const {
  std::vector<std::string> out;
  for (const auto& d : data) out.push_back(d.clip);
  return out;
}

namespace {

using Bad = std::function<InputError(const std::string&)>;

int read_schema_version(const json& j, const Bad& bad) {
  if (!j.contains("schema_version")) return 0;
  if (!j["schema_version"].is_number_integer()) throw bad("schema_version is not an integer");
  const int v = j["schema_version"].get<int>();
  if (v > kManifestSchemaVersion || v < 1)
    throw bad(fmt::format("schema_version {} is not one this bapbench reads (0..{}): made by a newer bapbench?", v,
                          kManifestSchemaVersion));
  return v;
}

void read_machine(const json& j, const Bad& bad) {
  if (!j.contains("machine")) return;
  if (!j["machine"].is_object()) throw bad("machine is not an object");
  if (!j["machine"].contains("cpu")) return;
  const json& cpu = j["machine"]["cpu"];
  if (!cpu.is_object()) throw bad("machine.cpu is not an object");
  if (cpu.contains("model_name") && !cpu["model_name"].is_string()) throw bad("machine.cpu.model_name is not a string");
}

std::vector<std::string> read_folders(const json& j, const Bad& bad) {
  if (!j.contains("folders") || !j["folders"].is_array()) throw bad("has no folders array");
  std::vector<std::string> out;
  for (const auto& f : j["folders"]) {
    if (!f.is_string() || !folder_name(f.get<std::string>()))
      throw bad("folders holds '" + (f.is_string() ? f.get<std::string>() : f.dump()) + "', not a folder name");
    out.push_back(f.get<std::string>());
  }
  return out;
}

std::vector<ManifestClip> read_data(const json& j, const Bad& bad) {
  if (!j.contains("data") || !j["data"].is_array()) throw bad("has no data array");
  std::vector<ManifestClip> out;
  for (const auto& d : j["data"]) {
    if (!d.is_object() || !d.contains("clip") || !d["clip"].is_string()) throw bad("a data entry has no clip name");
    if (d.contains("index") && !d["index"].is_number_unsigned()) throw bad("a data entry's index is not a count");
    ManifestClip c{d["clip"].get<std::string>(), std::nullopt, d};
    if (d.contains("index")) c.index = d["index"].get<std::size_t>();
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ManifestSkipped> read_skipped(const json& j, const Bad& bad) {
  std::vector<ManifestSkipped> out;
  if (!j.contains("skipped")) return out;
  if (!j["skipped"].is_array()) throw bad("skipped is not an array");
  for (const auto& k : j["skipped"]) {
    if (!k.is_object()) throw bad("a skipped entry is not {path, error}");
    out.push_back({k.value("path", std::string()), k.value("error", std::string("?"))});
  }
  return out;
}

std::optional<ManifestCorpus> read_corpus(const json& j, const Bad& bad) {
  if (!j.contains("corpus")) return std::nullopt;
  const json& c = j["corpus"];
  if (!c.is_object() || !c.contains("fingerprint") || !c["fingerprint"].is_string() || !c.contains("clips") ||
      !c["clips"].is_number_unsigned())
    throw bad("corpus is not {fingerprint, clips}");
  return ManifestCorpus{c["fingerprint"].get<std::string>(), c["clips"].get<std::size_t>(),
                        c.value("source", std::string())};
}

std::optional<ManifestShard> read_shard(const json& j, const Bad& bad) {
  if (!j.contains("shard")) return std::nullopt;
  const json& s = j["shard"];
  if (!s.is_object() || !s.contains("k") || !s["k"].is_number_integer() || !s.contains("n") ||
      !s["n"].is_number_integer() || !s.contains("clips") || !s["clips"].is_number_unsigned())
    throw bad("shard is not {k, n, clips}");
  ManifestShard m{s["k"].get<int>(), s["n"].get<int>(), s["clips"].get<std::size_t>(), std::nullopt, std::nullopt};
  if (m.n < 1 || m.k < 1 || m.k > m.n) throw bad(fmt::format("shard {}/{} does not exist", m.k, m.n));
  if (s.contains("assignment") && s["assignment"].is_string()) m.assignment = s["assignment"].get<std::string>();
  if (s.contains("merged_from") && s["merged_from"].is_number_unsigned()) m.merged_from = s["merged_from"].get<std::size_t>();
  return m;
}

std::optional<ManifestTimeLimit> read_time_limit(const json& j, const Bad& bad) {
  if (!j.contains("time_limit")) return std::nullopt;
  const json& t = j["time_limit"];
  if (!t.is_object()) throw bad("time_limit is not an object");
  ManifestTimeLimit m;
  m.seconds = t.contains("seconds") && t["seconds"].is_number() ? t["seconds"].get<double>() : 0;
  m.cut_short = t.value("cut_short", false);
  if (t.contains("skipped") && t["skipped"].is_array())
    for (const auto& k : t["skipped"]) m.skipped.push_back(k.is_string() ? k.get<std::string>() : k.dump());
  return m;
}

std::vector<ManifestPart> read_parts(const json& j) {
  std::vector<ManifestPart> out;
  if (!j.contains("shards") || !j["shards"].is_array()) return out;
  for (const auto& p : j["shards"]) {
    if (!p.is_object()) continue;
    out.push_back({p.value("k", 1), p.value("n", 1), p.value("dir", std::string()), p.value("cpu", std::string()),
                   p.value("date", std::string()), p.value("command", std::string()), p.value("elapsed_s", 0.0),
                   p.value("clips", std::size_t{0})});
  }
  return out;
}

std::string string_at(const json& j, const char* key) {
  return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
}

json section(const json& j, const char* key) { return j.contains(key) ? j[key] : json(); }

}  // namespace

RunManifest RunManifest::from_json(nlohmann::json j, const std::string& file) {
  const Bad bad = [&](const std::string& what) { return InputError::whole_file(file, what); };
  if (!j.is_object()) throw bad("is not a JSON object");
  RunManifest m;
  m.schema_version = read_schema_version(j, bad);
  if (!j.contains("git_commit") || !j["git_commit"].is_string()) throw bad("has no git_commit string");
  m.git_commit = j["git_commit"].get<std::string>();
  if (j.contains("options") && !j["options"].is_object()) throw bad("options is not an object");
  if (j.contains("options")) m.options = j["options"];
  read_machine(j, bad);
  m.folders = read_folders(j, bad);
  m.data = read_data(j, bad);
  m.skipped = read_skipped(j, bad);
  if (j.contains("tsc_hz") && j["tsc_hz"].is_number() && j["tsc_hz"].get<double>() > 0) {
    m.tsc_hz = j["tsc_hz"].get<double>();
  } else if (j.contains("tsc") && j["tsc"].is_object() && j["tsc"].contains("hz") && j["tsc"]["hz"].is_number() &&
             j["tsc"]["hz"].get<double>() > 0) {
    m.tsc_hz = j["tsc"]["hz"].get<double>();  // version 0 recorded it there only
    if (j.contains("tsc_hz") && j["tsc_hz"].is_string()) m.tsc_unavailable = j["tsc_hz"].get<std::string>();
  } else if (j.contains("tsc_hz") && j["tsc_hz"].is_string()) {
    m.tsc_unavailable = j["tsc_hz"].get<std::string>();
  }
  m.corpus = read_corpus(j, bad);
  m.shard = read_shard(j, bad);
  m.time_limit = read_time_limit(j, bad);
  if (j.contains("keep_going") && j["keep_going"].is_boolean()) m.keep_going = j["keep_going"].get<bool>();
  if (j.contains("elapsed_s") && j["elapsed_s"].is_number()) m.elapsed_s = j["elapsed_s"].get<double>();
  m.date = string_at(j, "date");
  m.command = string_at(j, "command");
  m.parts = read_parts(j);
  if (j.contains("merged") && j["merged"].is_object())
    m.merged = ManifestMerge{string_at(j["merged"], "date"), string_at(j["merged"], "command"),
                             j["merged"].value("shards", std::size_t{0})};
  m.machine = section(j, "machine");
  m.tsc = section(j, "tsc");
  m.build = section(j, "build");
  m.meters = section(j, "meters");
  m.models = section(j, "models");
  m.machine_state = section(j, "machine_state");
  // What is left is another bapbench's: kept as it was.
  for (const char* key : {"schema_version", "git_commit", "date", "command", "folders", "tsc_hz", "tsc", "corpus",
                          "shard", "data", "skipped", "keep_going", "time_limit", "elapsed_s", "shards", "merged",
                          "machine", "build", "meters", "models", "machine_state", "options"})
    j.erase(key);
  m.extra = std::move(j);
  return m;
}

json RunManifest::to_json() const {
  json j = extra.is_object() ? extra : json::object();
  j["schema_version"] = kManifestSchemaVersion;
  j["git_commit"] = git_commit;
  if (!date.empty()) j["date"] = date;
  if (!command.empty()) j["command"] = command;
  j["folders"] = folders;
  if (tsc_hz) j["tsc_hz"] = *tsc_hz;
  else if (!tsc_unavailable.empty()) j["tsc_hz"] = tsc_unavailable;
  for (const auto& [key, value] : {std::pair<const char*, const json*>{"machine", &machine}, {"tsc", &tsc},
                                   {"build", &build}, {"meters", &meters}, {"models", &models},
                                   {"machine_state", &machine_state}})
    if (!value->is_null()) j[key] = *value;
  j["options"] = options.is_object() ? options : json::object();
  j["data"] = json::array();
  for (const auto& d : data) {
    json e = d.record.is_object() ? d.record : json::object();
    e["clip"] = d.clip;
    if (d.index) e["index"] = *d.index;
    j["data"].push_back(std::move(e));
  }
  j["skipped"] = json::array();
  for (const auto& s : skipped) j["skipped"].push_back({{"path", s.path}, {"error", s.error}});
  if (keep_going) j["keep_going"] = *keep_going;
  if (corpus) {
    j["corpus"] = {{"fingerprint", corpus->fingerprint}, {"clips", corpus->clips}, {"source", corpus->source}};
  }
  if (shard) {
    j["shard"] = {{"k", shard->k}, {"n", shard->n}, {"clips", shard->clips}};
    if (shard->assignment) j["shard"]["assignment"] = *shard->assignment;
    if (shard->merged_from) j["shard"]["merged_from"] = *shard->merged_from;
  }
  if (time_limit)
    j["time_limit"] = {{"seconds", time_limit->seconds}, {"cut_short", time_limit->cut_short}, {"skipped", time_limit->skipped}};
  if (elapsed_s) j["elapsed_s"] = *elapsed_s;
  if (!parts.empty()) {
    j["shards"] = json::array();
    for (const auto& p : parts)
      j["shards"].push_back({{"k", p.k}, {"n", p.n}, {"dir", p.dir}, {"cpu", p.cpu}, {"date", p.date},
                             {"elapsed_s", p.elapsed_s}, {"clips", p.clips}, {"command", p.command}});
  }
  if (merged) j["merged"] = {{"date", merged->date}, {"command", merged->command}, {"shards", merged->shards}};
  return j;
}

RunManifest read_manifest(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw IoError(dir.string(), "not a folder");
  const fs::path file = dir / "machine.json";
  if (!fs::exists(file, ec))
    throw InputError::whole_file(
        file.string(), fmt::format("missing: not a finished {} folder (did it fail, or is it still running?)", what));
  json j;
  try {
    j = json::parse(read_text_file(file, kManifestMaxBytes));
  } catch (const json::exception& e) {
    throw InputError::whole_file(file.string(), std::string("not valid JSON: ") + e.what());
  }
  return RunManifest::from_json(std::move(j), file.string());
}

void write_manifest(const fs::path& dir, const RunManifest& m) {
  write_file_atomic(dir / "machine.json", m.to_json().dump(2) + "\n");
}

std::string results_commit(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir / "machine.json", ec)) return {};
  try {
    return read_manifest(dir).git_commit;
  } catch (const std::exception&) {
    return "unreadable";
  }
}

}  // namespace bap::report

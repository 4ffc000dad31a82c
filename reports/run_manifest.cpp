#include "reports/run_manifest.h"

#include <fmt/format.h>

#include "base/atomic_file.h"
#include "base/error.h"

namespace bap::report {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

bool folder_name(const std::string& s) { return !s.empty() && s != ".." && s != "." && s.find('/') == std::string::npos; }

}  // namespace

std::string RunManifest::cpu_name() const {
  const json* cpu = doc.contains("machine") && doc["machine"].is_object() && doc["machine"].contains("cpu")
                        ? &doc["machine"]["cpu"]
                        : nullptr;
  if (cpu && cpu->contains("model_name") && (*cpu)["model_name"].is_string()) return (*cpu)["model_name"];
  return "unknown CPU";
}

std::string RunManifest::cpu_label() const {
  const json& m = doc.contains("machine") ? doc["machine"] : json::object();
  if (m.is_object() && m.contains("cpu") && m["cpu"].is_object() && m["cpu"].contains("midr")) {
    const json& midr = m["cpu"]["midr"];
    if (midr.is_object() && midr.contains("code") && midr["code"].is_string())
      return fmt::format("{} ({})", cpu_name(), midr["code"].get<std::string>());
  }
  return cpu_name();
}

std::string RunManifest::cpu_key() const {
  const json cpu = doc.contains("machine") && doc["machine"].is_object() && doc["machine"].contains("cpu")
                       ? doc["machine"]["cpu"]
                       : json::object();
  auto str = [&](const char* key) { return cpu.contains(key) ? cpu[key].dump() : std::string("null"); };
  return fmt::format("{}|{}|{}|{}|{}{}", str("vendor"), str("family"), str("model"), str("stepping"), str("model_name"),
                     // aarch64: the MIDR (implementer/part and rNpM) names the CPU type where family/model/stepping are absent.
                     cpu.contains("midr") && cpu["midr"].is_object()
                         ? fmt::format("|{}", cpu["midr"].value("code", std::string()))
                         : std::string());
}

std::vector<std::string> RunManifest::clips() const {
  std::vector<std::string> out;
  for (const auto& d : doc["data"]) out.push_back(d["clip"].get<std::string>());
  return out;
}

const json& RunManifest::options() const { return doc["options"]; }

RunManifest RunManifest::from_json(nlohmann::json j, const std::string& file) {
  auto bad = [&](const std::string& what) { return InputError::whole_file(file, what); };
  if (!j.is_object()) throw bad("is not a JSON object");
  RunManifest m;
  if (!j.contains("schema_version")) {
    m.schema_version = 0;
  } else if (!j["schema_version"].is_number_integer()) {
    throw bad("schema_version is not an integer");
  } else {
    m.schema_version = j["schema_version"].get<int>();
    if (m.schema_version > kManifestSchemaVersion || m.schema_version < 1)
      throw bad(fmt::format("schema_version {} is not one this bapbench reads (0..{}): made by a newer bapbench?",
                            m.schema_version, kManifestSchemaVersion));
  }
  if (!j.contains("git_commit") || !j["git_commit"].is_string()) throw bad("has no git_commit string");
  m.git_commit = j["git_commit"].get<std::string>();
  if (!j.contains("options")) j["options"] = json::object();
  if (!j["options"].is_object()) throw bad("options is not an object");
  if (j.contains("machine")) {
    if (!j["machine"].is_object()) throw bad("machine is not an object");
    if (j["machine"].contains("cpu")) {
      const json& cpu = j["machine"]["cpu"];
      if (!cpu.is_object()) throw bad("machine.cpu is not an object");
      if (cpu.contains("model_name") && !cpu["model_name"].is_string()) throw bad("machine.cpu.model_name is not a string");
    }
  }
  if (!j.contains("folders") || !j["folders"].is_array()) throw bad("has no folders array");
  for (const auto& f : j["folders"]) {
    if (!f.is_string() || !folder_name(f.get<std::string>()))
      throw bad("folders holds '" + (f.is_string() ? f.get<std::string>() : f.dump()) + "', not a folder name");
    m.folders.push_back(f.get<std::string>());
  }
  if (!j.contains("data") || !j["data"].is_array()) throw bad("has no data array");
  for (const auto& d : j["data"]) {
    if (!d.is_object() || !d.contains("clip") || !d["clip"].is_string()) throw bad("a data entry has no clip name");
    if (d.contains("index") && !d["index"].is_number_unsigned()) throw bad("a data entry's index is not a count");
  }
  if (j.contains("skipped") && !j["skipped"].is_array()) throw bad("skipped is not an array");
  if (j.contains("tsc_hz") && j["tsc_hz"].is_number() && j["tsc_hz"].get<double>() > 0) {
    m.tsc_hz = j["tsc_hz"].get<double>();
  } else if (j.contains("tsc") && j["tsc"].is_object() && j["tsc"].contains("hz") && j["tsc"]["hz"].is_number() &&
             j["tsc"]["hz"].get<double>() > 0) {
    m.tsc_hz = j["tsc"]["hz"].get<double>();  // version 0 recorded it there only
  }
  if (j.contains("corpus")) {
    const json& c = j["corpus"];
    if (!c.is_object() || !c.contains("fingerprint") || !c["fingerprint"].is_string() || !c.contains("clips") ||
        !c["clips"].is_number_unsigned())
      throw bad("corpus is not {fingerprint, clips}");
    m.corpus = ManifestCorpus{c["fingerprint"].get<std::string>(), c["clips"].get<std::size_t>()};
  }
  if (j.contains("shard")) {
    const json& s = j["shard"];
    if (!s.is_object() || !s.contains("k") || !s["k"].is_number_integer() || !s.contains("n") ||
        !s["n"].is_number_integer() || !s.contains("clips") || !s["clips"].is_number_unsigned())
      throw bad("shard is not {k, n, clips}");
    m.shard = ManifestShard{s["k"].get<int>(), s["n"].get<int>(), s["clips"].get<std::size_t>()};
    if (m.shard->n < 1 || m.shard->k < 1 || m.shard->k > m.shard->n)
      throw bad(fmt::format("shard {}/{} does not exist", m.shard->k, m.shard->n));
  }
  if (j.contains("time_limit")) {
    if (!j["time_limit"].is_object()) throw bad("time_limit is not an object");
    m.cut_short = j["time_limit"].value("cut_short", false);
  }
  m.doc = std::move(j);
  return m;
}

json RunManifest::to_json() const {
  json j = doc;
  j["schema_version"] = kManifestSchemaVersion;
  j["git_commit"] = git_commit;
  j["folders"] = folders;
  if (!j.contains("data")) j["data"] = json::array();
  if (!j.contains("options")) j["options"] = json::object();
  if (corpus) {
    if (!j["corpus"].is_object()) j["corpus"] = json::object();
    j["corpus"]["fingerprint"] = corpus->fingerprint;
    j["corpus"]["clips"] = corpus->clips;
  }
  if (shard) {
    if (!j["shard"].is_object()) j["shard"] = json::object();
    j["shard"]["k"] = shard->k;
    j["shard"]["n"] = shard->n;
    j["shard"]["clips"] = shard->clips;
  }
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

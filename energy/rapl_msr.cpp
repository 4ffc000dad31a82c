// RAPL through /dev/cpu/N/msr (Intel, and AMD family 17h and later).
#include "energy/rapl_msr.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <nlohmann/json.hpp>

#include "base/atomic_file.h"
#include "base/error.h"
#include "energy/clock.h"
#include "energy/impl/sysfs.h"
#include "energy/machine.h"
#include "energy/rapl.h"

namespace bap {
namespace {
using energy_impl::errno_text;

class MsrDevice final : public MsrAccess {
 public:
  MsrDevice(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~MsrDevice() override { ::close(fd_); }
  std::optional<std::uint64_t> read(std::uint32_t address, int& err) const override {
    std::uint64_t v = 0;
    ssize_t n = ::pread(fd_, &v, sizeof v, static_cast<off_t>(address));
    if (n != static_cast<ssize_t>(sizeof v)) {
      err = n < 0 ? errno : EIO;
      return std::nullopt;
    }
    err = 0;
    return v;
  }
  std::string describe() const override { return path_; }

 private:
  int fd_;
  std::string path_;
};

class MsrReader final : public RaplReader {
 public:
  MsrReader(std::shared_ptr<MsrAccess> msr, std::vector<RaplDomain> domains, std::vector<std::uint32_t> addresses,
            std::vector<std::pair<std::string, std::string>> skipped)
      : msr_(std::move(msr)), addresses_(std::move(addresses)) {
    domains_ = std::move(domains);
    skipped_ = std::move(skipped);
  }
  RaplSource source() const override { return RaplSource::msr; }
  RaplSample sample() const override {
    RaplSample s;
    s.raw.reserve(addresses_.size());
    for (auto a : addresses_) {
      int err = 0;
      auto v = msr_->read(a, err);
      s.raw.push_back(v ? std::optional<std::uint64_t>(msr_energy_count(*v)) : std::nullopt);
    }
    s.t_ns = steady_now_ns();
    return s;
  }

 private:
  std::shared_ptr<MsrAccess> msr_;
  std::vector<std::uint32_t> addresses_;
};

std::uint64_t parse_hex_or_throw(const std::string& text, const std::string& file, const std::string& what) {
  char* end = nullptr;
  errno = 0;
  unsigned long long v = std::strtoull(text.c_str(), &end, 0);
  if (text.empty() || errno != 0 || end != text.c_str() + text.size())
    throw InputError::whole_file(file, fmt::format("{} '{}' is not a number (0x... or decimal)", what, text));
  return v;
}
}  // namespace

RaplUnits decode_rapl_units(std::uint64_t reg) {
  RaplUnits u;
  u.power_bits = static_cast<unsigned>(reg & 0xF);
  u.energy_bits = static_cast<unsigned>((reg >> 8) & 0x1F);
  u.time_bits = static_cast<unsigned>((reg >> 16) & 0xF);
  u.watts_per_unit = 1.0 / static_cast<double>(std::uint64_t{1} << u.power_bits);
  u.joules_per_unit = 1.0 / static_cast<double>(std::uint64_t{1} << u.energy_bits);
  u.seconds_per_unit = 1.0 / static_cast<double>(std::uint64_t{1} << u.time_bits);
  return u;
}

std::optional<MsrLayout> rapl_msr_layout(const std::string& vendor, int family, int model, int cpu,
                                         std::string& why_not) {
  MsrLayout l;
  if (vendor == "GenuineIntel") {
    // Server parts (Haswell-EP onwards, Xeon Phi) count DRAM energy in 2^-16 J regardless of 0x606 (Intel SDM;
    // the kernel's intel_rapl driver does the same).
    const bool server_dram = family == 6 && (model == 0x3F || model == 0x4F || model == 0x56 || model == 0x55 ||
                                             model == 0x6A || model == 0x6C || model == 0x8F || model == 0xCF ||
                                             model == 0x57 || model == 0x85);
    l.vendor = "intel";
    l.unit_register = 0x606;  // MSR_RAPL_POWER_UNIT
    l.domains = {{"package-0", 0x611},          // MSR_PKG_ENERGY_STATUS
                 {"package-0:core", 0x639},     // MSR_PP0_ENERGY_STATUS
                 {"package-0:uncore", 0x641},   // MSR_PP1_ENERGY_STATUS (client parts)
                 {"package-0:dram", 0x619, server_dram ? 1.0 / 65536 : 0.0}};  // MSR_DRAM_ENERGY_STATUS
    return l;
  }
  if (vendor == "AuthenticAMD" || vendor == "HygonGenuine") {
    if (family < 0x17) {
      why_not = fmt::format("AMD family {:#x} has no RAPL MSRs (family 17h and later do)", family);
      return std::nullopt;
    }
    l.vendor = "amd";
    l.unit_register = 0xC0010299;  // Core::X86::Msr::RAPL_PWR_UNIT
    l.domains = {{"package-0", 0xC001029B},                          // PKG_ENERGY_STAT
                 {fmt::format("cpu{}:core", cpu), 0xC001029A}};      // CORE_ENERGY_STAT, per core
    return l;
  }
  why_not = fmt::format("no RAPL MSR layout for vendor '{}'", vendor);
  return std::nullopt;
}

std::unique_ptr<MsrAccess> open_msr_device(const std::filesystem::path& root, int cpu, std::string& why_not) {
  auto path = energy_impl::under_root(root, fmt::format("/dev/cpu/{}/msr", cpu));
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) return std::make_unique<MsrDevice>(fd, path.string());
  int err = errno;
  if (err == ENOENT)
    why_not = fmt::format("{} absent: load the msr driver (`sudo modprobe msr`)", path.string());
  else if (err == EACCES || err == EPERM)
    why_not = fmt::format("{}: {}: reading MSRs needs root (or CAP_SYS_RAWIO and read access to the device)",
                          path.string(), errno_text(err));
  else
    why_not = fmt::format("{}: {}", path.string(), errno_text(err));
  return nullptr;
}

std::shared_ptr<RecordedMsr> RecordedMsr::load(const std::filesystem::path& file) {
  std::string text = read_text_file(file, 1 << 20);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError::at_byte(file.string(), e.byte, "not valid JSON");
  }
  if (!j.is_object() || !j.contains("registers") || !j["registers"].is_object())
    throw InputError::whole_file(file.string(), "expected an object with a \"registers\" object");
  auto r = std::shared_ptr<RecordedMsr>(new RecordedMsr());
  r->source_ = file.string();
  for (const auto& [key, values] : j["registers"].items()) {
    std::uint64_t address = parse_hex_or_throw(key, file.string(), "register address");
    if (address > 0xFFFFFFFFu) throw InputError::whole_file(file.string(), "register address " + key + " above 32 bits");
    if (!values.is_array() || values.empty())
      throw InputError::whole_file(file.string(), "register " + key + ": expected a non-empty array of values");
    auto& v = r->values_[static_cast<std::uint32_t>(address)];
    for (const auto& x : values) {
      if (!x.is_string()) throw InputError::whole_file(file.string(), "register " + key + ": values must be strings");
      v.push_back(parse_hex_or_throw(x.get<std::string>(), file.string(), "register " + key + " value"));
    }
  }
  return r;
}

std::optional<std::uint64_t> RecordedMsr::read(std::uint32_t address, int& err) const {
  auto it = values_.find(address);
  if (it == values_.end()) {
    err = EIO;  // what the msr driver returns for a register the CPU does not implement
    return std::nullopt;
  }
  std::size_t& k = next_[address];
  std::uint64_t v = it->second[std::min(k, it->second.size() - 1)];
  ++k;
  err = 0;
  return v;
}

RaplOpen open_msr_reader(const std::filesystem::path& root, int cpu, std::shared_ptr<MsrAccess> msr) {
  RaplOpen out;
  MachineInfo m = read_machine_info(root);
  if (!m.arm_cores.empty()) {
    out.why_not = "an ARM CPU (" + m.model_name + "): RAPL MSRs are x86 only";
    return out;
  }
  if (m.vendor.empty() || !m.family) {
    out.why_not = "CPU vendor/family unknown (" + energy_impl::under_root(root, "/proc/cpuinfo").string() + " unreadable)";
    return out;
  }
  auto layout = rapl_msr_layout(m.vendor, *m.family, m.model.value_or(-1), cpu, out.why_not);
  if (!layout) return out;
  if (!msr) {
    std::unique_ptr<MsrAccess> dev = open_msr_device(root, cpu, out.why_not);
    if (!dev) return out;
    msr = std::move(dev);
  }
  int err = 0;
  auto units_reg = msr->read(layout->unit_register, err);
  if (!units_reg) {
    out.why_not = fmt::format("{}: unit register {:#x} unreadable ({}): no RAPL here (VMs rarely pass it through)",
                              msr->describe(), layout->unit_register, errno_text(err));
    return out;
  }
  RaplUnits units = decode_rapl_units(*units_reg);
  std::vector<RaplDomain> domains;
  std::vector<std::uint32_t> addresses;
  std::vector<std::pair<std::string, std::string>> skipped;
  for (const auto& d : layout->domains) {
    auto probe = msr->read(d.address, err);
    if (!probe) {
      skipped.push_back({d.name, fmt::format("MSR {:#x} unreadable ({}): this part does not implement the domain",
                                             d.address, errno_text(err))});
      continue;
    }
    RaplDomain rd;
    rd.name = d.name;
    rd.id = fmt::format("msr{:#x}@cpu{}", d.address, cpu);
    rd.joules_per_unit = d.fixed_joules_per_unit > 0 ? d.fixed_joules_per_unit : units.joules_per_unit;
    rd.wrap_modulus = kMsrEnergyModulus;
    domains.push_back(std::move(rd));
    addresses.push_back(d.address);
  }
  if (domains.empty()) {
    out.why_not = fmt::format("{}: no energy status register readable", msr->describe());
    return out;
  }
  out.reader = std::make_unique<MsrReader>(std::move(msr), std::move(domains), std::move(addresses), std::move(skipped));
  return out;
}

}  // namespace bap

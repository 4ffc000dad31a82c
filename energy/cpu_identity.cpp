#include "energy/cpu_identity.h"

#include <fmt/format.h>

#include <charconv>

namespace bap {
namespace {

struct Implementer {
  unsigned code;
  const char* name;
};
// The codes ARM assigns (Arm ARM, MIDR_EL1.Implementer), as the Linux kernel's cputype.h names them.
constexpr Implementer kImplementers[] = {
    {0x41, "ARM"},     {0x42, "Broadcom"}, {0x43, "Cavium"},  {0x46, "Fujitsu"},  {0x48, "HiSilicon"},
    {0x4e, "NVIDIA"},  {0x50, "APM"},      {0x51, "Qualcomm"}, {0x53, "Samsung"}, {0x61, "Apple"},
    {0x6d, "Microsoft"}, {0xc0, "Ampere"},
};

struct Part {
  unsigned implementer, part;
  const char* name;
  const char* pmu;  // libpfm4's core PMU name, "" where it has none
};
// aarch64 parts (the kernel's arch/arm64/include/asm/cputype.h and the vendors' technical reference manuals).
constexpr Part kParts[] = {
    {0x41, 0xd02, "Cortex-A34", ""},          {0x41, 0xd03, "Cortex-A53", "arm_ac53"},
    {0x41, 0xd04, "Cortex-A35", ""},          {0x41, 0xd05, "Cortex-A55", ""},
    {0x41, 0xd06, "Cortex-A65", ""},          {0x41, 0xd07, "Cortex-A57", "arm_ac57"},
    {0x41, 0xd08, "Cortex-A72", ""},          {0x41, 0xd09, "Cortex-A73", ""},
    {0x41, 0xd0a, "Cortex-A75", ""},          {0x41, 0xd0b, "Cortex-A76", "arm_a76"},
    {0x41, 0xd0c, "Neoverse N1", "arm_n1"},   {0x41, 0xd0d, "Cortex-A77", ""},
    {0x41, 0xd0e, "Cortex-A76AE", ""},        {0x41, 0xd40, "Neoverse V1", "arm_v1"},
    {0x41, 0xd41, "Cortex-A78", ""},          {0x41, 0xd42, "Cortex-A78AE", ""},
    {0x41, 0xd43, "Cortex-A65AE", ""},        {0x41, 0xd44, "Cortex-X1", ""},
    {0x41, 0xd46, "Cortex-A510", ""},         {0x41, 0xd47, "Cortex-A710", ""},
    {0x41, 0xd48, "Cortex-X2", ""},           {0x41, 0xd49, "Neoverse N2", "arm_n2"},
    {0x41, 0xd4a, "Neoverse E1", ""},         {0x41, 0xd4b, "Cortex-A78C", ""},
    {0x41, 0xd4c, "Cortex-X1C", ""},          {0x41, 0xd4d, "Cortex-A715", ""},
    {0x41, 0xd4e, "Cortex-X3", ""},           {0x41, 0xd4f, "Neoverse V2", "arm_v2"},
    {0x41, 0xd80, "Cortex-A520", ""},         {0x41, 0xd81, "Cortex-A720", ""},
    {0x41, 0xd82, "Cortex-X4", ""},           {0x41, 0xd84, "Neoverse V3", ""},
    {0x41, 0xd85, "Cortex-X925", ""},         {0x41, 0xd87, "Cortex-A725", ""},
    {0x41, 0xd8e, "Neoverse N3", ""},
    {0x42, 0x516, "ThunderX2 (Vulcan)", "arm_thunderx2"},
    {0x43, 0x0a1, "ThunderX 88XX", ""},       {0x43, 0x0af, "ThunderX2 99xx", "arm_thunderx2"},
    {0x43, 0x0b8, "ThunderX3", ""},
    {0x46, 0x001, "A64FX", "arm_a64fx"},
    {0x48, 0xd01, "Kunpeng 920 (TaiShan v110)", "arm_kunpeng"},
    {0x4e, 0x003, "Denver 2", ""},            {0x4e, 0x004, "Carmel", ""},
    {0x50, 0x000, "X-Gene", "arm_xgene"},
    {0x51, 0x800, "Kryo 2xx Gold", ""},       {0x51, 0x801, "Kryo 2xx Silver", ""},
    {0x51, 0x802, "Kryo 3xx Gold", ""},       {0x51, 0x803, "Kryo 3xx Silver", ""},
    {0x51, 0x804, "Kryo 4xx Gold", ""},       {0x51, 0x805, "Kryo 4xx Silver", ""},
    {0x51, 0xc00, "Falkor", ""},              {0x51, 0x001, "Oryon", ""},
    {0x61, 0x022, "M1 Icestorm", ""},         {0x61, 0x023, "M1 Firestorm", ""},
    {0x61, 0x032, "M2 Blizzard", ""},         {0x61, 0x033, "M2 Avalanche", ""},
    {0xc0, 0xac3, "AmpereOne", ""},           {0xc0, 0xac4, "AmpereOne A", ""},
};

const Part* find_part(unsigned implementer, unsigned part) {
  for (const auto& p : kParts)
    if (p.implementer == implementer && p.part == part) return &p;
  return nullptr;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

// "0x41", "0xd0c", "1" (cpuinfo writes implementer/part/variant in hex, revision in decimal).
std::optional<unsigned> parse_number(std::string_view s, unsigned max) {
  s = trim(s);
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) s.remove_prefix(2), base = 16;
  unsigned v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (s.empty() || ec != std::errc{} || p != s.data() + s.size() || v > max) return std::nullopt;
  return v;
}

}  // namespace

std::string ArmMidr::implementer_name() const {
  for (const auto& i : kImplementers)
    if (i.code == implementer) return i.name;
  return fmt::format("implementer {:#04x}", implementer);
}

std::string ArmMidr::part_name() const {
  const Part* p = find_part(implementer, part);
  return p ? p->name : "";
}

std::string ArmMidr::name() const {
  const std::string p = part_name();
  return implementer_name() + " " + (p.empty() ? fmt::format("part {:#05x}", part) : p);
}

std::string ArmMidr::code() const {
  std::string s = fmt::format("{:#04x}/{:#05x}", implementer, part);
  if (variant && revision) s += fmt::format(" r{}p{}", *variant, *revision);
  return s;
}

std::string ArmMidr::libpfm_pmu() const {
  const Part* p = find_part(implementer, part);
  return p ? p->pmu : "";
}

std::vector<ArmMidr> parse_arm_midrs(std::string_view text) {
  std::vector<ArmMidr> out;
  // -1: not seen (plain ints: GCC 12 misreads optionals copied in a loop as maybe-uninitialized)
  long implementer = -1, part = -1, variant = -1, revision = -1;
  bool seen_processor = false;
  auto flush = [&] {
    if (implementer >= 0 && part >= 0) {
      ArmMidr m;
      m.implementer = static_cast<unsigned>(implementer);
      m.part = static_cast<unsigned>(part);
      if (variant >= 0) m.variant = static_cast<unsigned>(variant);
      if (revision >= 0) m.revision = static_cast<unsigned>(revision);
      out.push_back(m);
    }
    implementer = part = variant = revision = -1;
  };
  auto number = [](std::string_view v, unsigned max) -> long {
    auto n = parse_number(v, max);
    return n ? static_cast<long>(*n) : -1;
  };
  while (!text.empty()) {
    const auto nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) continue;
    const std::string_view key = trim(line.substr(0, colon)), value = line.substr(colon + 1);
    if (key == "processor") {
      if (seen_processor) flush();
      seen_processor = true;
    } else if (key == "CPU implementer") implementer = number(value, 0xff);
    else if (key == "CPU part") part = number(value, 0xfff);
    else if (key == "CPU variant") variant = number(value, 0xf);
    else if (key == "CPU revision") revision = number(value, 0xf);
  }
  flush();
  return out;
}

std::optional<ArmMidr> parse_arm_midr(std::string_view text) {
  auto all = parse_arm_midrs(text);
  if (all.empty()) return std::nullopt;
  return all.front();
}

std::string arm_cpu_name(const std::vector<ArmMidr>& cores) {
  if (cores.empty()) return "";
  std::vector<std::pair<const ArmMidr*, int>> kinds;
  for (const auto& c : cores) {
    bool found = false;
    for (auto& [k, n] : kinds)
      if (k->implementer == c.implementer && k->part == c.part) ++n, found = true;
    if (!found) kinds.push_back({&c, 1});
  }
  if (kinds.size() == 1) return cores.front().name();
  std::string s;
  for (const auto& [k, n] : kinds) {
    const std::string part = k->part_name().empty() ? fmt::format("part {:#05x}", k->part) : k->part_name();
    s += (s.empty() ? k->implementer_name() + " " : std::string(" + ")) + fmt::format("{} x{}", part, n);
  }
  return s;
}

}  // namespace bap

#pragma once
// `bapbench encode` as a job: one motion through one codec, the stream written atomically (or to stdout),
// and its size, ratio, DEF, max error and encode time printed as text or JSON.
#include <string>

#include "codecs/codec.h"
#include "codecs/motion/motion.h"

namespace bap::bench {

struct EncodeJob {
  std::string codec_name;
  const Codec* codec = nullptr;  // made from the checked options
  std::string out;               // "-": stdout, the summary then on stderr (the path checked by the caller)
  bool euler_continuity = false;
  bool json = false;
};

void run_encode_job(const EncodeJob& job, const Motion& m);

}  // namespace bap::bench

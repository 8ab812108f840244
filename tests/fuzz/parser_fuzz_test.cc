// A property test of the three input parsers (issue #23): random mutations of the shared keys.json,
// truth.json and BVH files, each parsed (and the BVH imported); every outcome must be a value or an
// InputError of at most a few hundred bytes, never another exception, a crash or a hang. The seed
// is fixed (reproducible); VMOCAP_FUZZ_ITERATIONS sets the mutations per file (default 300, for
// CI), VMOCAP_FUZZ_SEED another seed. A failing input is written to the temporary folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "vmocap/bvh/bvh_file.h"
#include "vmocap/bvh/bvh_import.h"
#include "vmocap/core/error.h"
#include "vmocap/core/files.h"
#include "vmocap/core/motion_files.h"

namespace vmocap {
namespace {
namespace fs = std::filesystem;

fs::path Shared() { return fs::path(VMOCAP_SHARED_DIR) / "data"; }

int Iterations() {
  const char* text = std::getenv("VMOCAP_FUZZ_ITERATIONS");
  return text ? std::max(1, std::atoi(text)) : 300;
}

unsigned Seed() {
  const char* text = std::getenv("VMOCAP_FUZZ_SEED");
  return text ? static_cast<unsigned>(std::strtoul(text, nullptr, 10)) : 23u;
}

// Returns `text` with random edits: byte changes, structural characters, numbers at the edges of
// their types, deletions, duplications (of nesting, too) and truncation.
std::string Mutate(std::string text, std::mt19937& random) {
  static const std::vector<std::string> kTokens = {"[",
                                                   "]",
                                                   "{",
                                                   "}",
                                                   "\"",
                                                   ",",
                                                   ":",
                                                   "\\",
                                                   "\n",
                                                   "-",
                                                   "0",
                                                   "1e308",
                                                   "1e400",
                                                   "-1e-300",
                                                   "4294967316",
                                                   "-1",
                                                   "NaN",
                                                   "null",
                                                   "true",
                                                   "\"x\"",
                                                   "[[[[[[[[",
                                                   "ROOT",
                                                   "JOINT",
                                                   "End Site",
                                                   "MOTION",
                                                   "Frames:",
                                                   "3000000000",
                                                   "CHANNELS 6",
                                                   "Xposition",
                                                   "OFFSET",
                                                   "\xEF\xBB\xBF",
                                                   std::string(1, '\0'),
                                                   "\xFF"};
  static const std::vector<std::string> kNumbers = {"0",
                                                    "-0",
                                                    "1e-300",
                                                    "-1e-300",
                                                    "1e6",
                                                    "-1e7",
                                                    "1e308",
                                                    "1e400",
                                                    "360",
                                                    "99999999",
                                                    "-1",
                                                    "4294967316",
                                                    "2147483648",
                                                    "18446744073709551616",
                                                    "0.5",
                                                    "NaN",
                                                    "\"1\""};
  auto at = [&](size_t size) { return std::uniform_int_distribution<size_t>(0, size)(random); };
  // Half the inputs keep their structure and change only numbers (so that they reach the checks
  // behind the syntax); the others get any edits.
  const bool numbers_only = at(1) == 0;
  const int edits = std::uniform_int_distribution<int>(1, numbers_only ? 2 : 4)(random);
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const size_t pos = at(text.size() - 1);
    switch (numbers_only ? 5 : std::uniform_int_distribution<int>(0, 5)(random)) {
      case 0:
        text[pos] = static_cast<char>(std::uniform_int_distribution<int>(0, 255)(random));
        break;
      case 1:
        text.insert(pos, kTokens[at(kTokens.size() - 1)]);
        break;
      case 2:
        text.erase(pos, at(64));
        break;
      case 3: {
        const std::string piece = text.substr(pos, at(256));
        const int copies = std::uniform_int_distribution<int>(1, 200)(random);
        std::string repeated;
        for (int c = 0; c < copies; ++c) repeated += piece;
        text.insert(pos, repeated);
        break;
      }
      case 4:
        text.resize(pos);
        break;
      default: {
        // Replace a number with one at the edge of its type.
        const size_t digit = text.find_first_of("0123456789", pos);
        if (digit != std::string::npos) {
          const size_t end = text.find_first_not_of("0123456789.e-+", digit);
          text.replace(digit,
                       (end == std::string::npos ? text.size() : end) - digit,
                       kNumbers[at(kNumbers.size() - 1)]);
        }
      }
    }
  }
  return text;
}

// Runs `parse` on mutations of `path`; fails on anything but success or a short InputError.
template <typename Parse>
void Fuzz(const fs::path& path, Parse parse) {
  if (!fs::exists(path)) GTEST_SKIP() << path << " is absent (../shared not beside the checkout)";
  const std::string original = ReadTextFile(path);
  std::mt19937 random(Seed());
  int accepted = 0, refused = 0;
  for (int i = 0; i < Iterations(); ++i) {
    const std::string text = Mutate(original, random);
    const fs::path saved =
        fs::temp_directory_path() /
        ("vmocap_fuzz_" + std::to_string(::getpid()) + path.extension().string());
    try {
      parse(text);
      ++accepted;
    } catch (const InputError& e) {
      ++refused;
      if (std::string(e.what()).size() > 600) {
        WriteFileAtomically(saved, text);
        ADD_FAILURE() << "mutation " << i << " of " << path << " (saved as " << saved
                      << "): a message of " << std::string(e.what()).size() << " bytes";
      }
    } catch (const std::exception& e) {
      WriteFileAtomically(saved, text);
      ADD_FAILURE() << "mutation " << i << " of " << path << " (saved as " << saved
                    << "): not an InputError: " << e.what();
    }
  }
  std::printf("%s: %d mutations, %d accepted, %d refused with InputError\n",
              path.filename().c_str(),
              Iterations(),
              accepted,
              refused);
}

TEST(ParserFuzzTest, KeysJson) {
  Fuzz(Shared() / "renders" / "walk131_3q" / "keys.json", [](const std::string& text) {
    const KeysFile keys = KeysFromJson(text, "keys.json");
    CheckKeysForVideo(keys, 120, 640, 480, "keys.json");
  });
}

TEST(ParserFuzzTest, TruthAndResultJson) {
  Fuzz(Shared() / "renders" / "hop_turn" / "truth.json",
       [](const std::string& text) { MotionFromJson(text, "truth.json"); });
}

TEST(ParserFuzzTest, BvhParseAndImport) {
  const fs::path temporary =
      fs::temp_directory_path() / ("vmocap_fuzz_import_" + std::to_string(::getpid()) + ".bvh");
  int imports = 0;
  Fuzz(Shared() / "bvh" / "cmu_131_03_hop.bvh", [&](const std::string& text) {
    ParseBvh(text, "hop.bvh");
    // Only what parses goes on to the import (skeleton matching, units, dimensions, fitting).
    if (++imports % 2 != 0) return;
    WriteFileAtomically(temporary, text);
    ImportBvh(temporary);
  });
  fs::remove(temporary);
}

}  // namespace
}  // namespace vmocap

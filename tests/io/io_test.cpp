#include "logpsm/core/error.h"
#include "logpsm/io/atomic_file.h"
#include "logpsm/io/colour_map.h"
#include "logpsm/io/exr.h"
#include "logpsm/io/png.h"

#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace logpsm {
namespace {

namespace fs = std::filesystem;

// A fresh folder per test, removed afterwards, so leftovers of one test cannot pass another.
class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("logpsm_io_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<std::string> files_in_dir() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_)) {
      names.push_back(entry.path().filename().string());
    }
    return names;
  }

  fs::path dir_;
};

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST_F(IoTest, AtomicOutputLeavesNothingWhenNotCommitted) {
  const fs::path target = dir_ / "frame.exr";
  {
    AtomicOutput output(target);
    EXPECT_EQ(output.temp().parent_path(), target.parent_path());
    EXPECT_TRUE(fs::exists(output.temp()));
    std::ofstream(output.temp()) << "partial";
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(files_in_dir().empty());
}

TEST_F(IoTest, AtomicOutputLeavesNoTempFileAfterCommit) {
  const fs::path target = dir_ / "report.json";
  std::ofstream(target) << "old";
  {
    AtomicOutput output(target);
    std::ofstream(output.temp()) << "new";
    EXPECT_EQ(read_all(target), "old");  // readers see the old file until commit
    output.commit();
    EXPECT_TRUE(output.committed());
    EXPECT_THROW(output.commit(), std::logic_error);
  }
  EXPECT_EQ(read_all(target), "new");
  EXPECT_EQ(files_in_dir(), std::vector<std::string>{"report.json"});
}

TEST_F(IoTest, AtomicOutputTempNamesAreDistinctAndHidden) {
  const fs::path target = dir_ / "a.png";
  AtomicOutput first(target);
  AtomicOutput second(target);
  EXPECT_NE(first.temp(), second.temp());
  EXPECT_EQ(first.temp().filename().string().rfind(".a.png.tmp-", 0), 0u);
}

TEST_F(IoTest, AtomicOutputMoveTransfersOwnership) {
  const fs::path target = dir_ / "moved.txt";
  AtomicOutput first(target);
  const fs::path temp = first.temp();
  AtomicOutput second(std::move(first));
  EXPECT_EQ(second.temp(), temp);
  std::ofstream(second.temp()) << "x";
  second.commit();
  EXPECT_EQ(read_all(target), "x");
}

TEST_F(IoTest, AtomicOutputInMissingFolderNamesThePath) {
  const fs::path target = dir_ / "no_such_folder" / "out.exr";
  try {
    AtomicOutput output(target);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
}

TEST_F(IoTest, WriteTextAtomically) {
  const fs::path target = dir_ / "table.csv";
  write_text_atomically(target, "a,b\n1,2\n");
  EXPECT_EQ(read_all(target), "a,b\n1,2\n");
  EXPECT_EQ(files_in_dir().size(), 1u);
  EXPECT_THROW(write_text_atomically(dir_ / "missing" / "x.csv", "x"), InputError);
}

TEST(StaleTemporaries, NamesOfThePatternOnly) {
  std::string name;
  long pid = 0;
  EXPECT_TRUE(parse_temporary_name(".report.json.tmp-1234-987654", &name, &pid));
  EXPECT_EQ(name, "report.json");
  EXPECT_EQ(pid, 1234);
  EXPECT_TRUE(parse_temporary_name(".a.tmp-b.tmp-5-6", &name, &pid));
  EXPECT_EQ(name, "a.tmp-b");
  for (const char* other : {"report.json", ".report.json", "report.json.tmp-1-2", ".tmp-1-2",
                            ".x.tmp-1-", ".x.tmp--2", ".x.tmp-a-2", ".x.tmp-1-2b", ".x.tmp-1"})
    EXPECT_FALSE(parse_temporary_name(other)) << other;
}

// Removes the temporaries of the named files whose writer is gone; a live writer's (this
// process's, pid 1's), other names and other files stay.
TEST_F(IoTest, StaleTemporariesOfTheFilesWrittenAreRemoved) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  const std::string dead = std::to_string(child), self = std::to_string(::getpid());
  fs::create_directories(dir_ / "sub");
  const std::vector<std::string> removed = {".report.json.tmp-" + dead + "-1",
                                            "sub/.md.png.tmp-" + dead + "-2"};
  const std::vector<std::string> kept = {".report.json.tmp-" + self + "-3", ".report.json.tmp-1-4",
                                         ".other.txt.tmp-" + dead + "-5", "report.json",
                                         ".report.json.tmp-x"};
  for (const auto& n : removed) std::ofstream(dir_ / n) << "x";
  for (const auto& n : kept) std::ofstream(dir_ / n) << "x";
  EXPECT_EQ(remove_stale_temporaries({dir_ / "report.json", dir_ / "sub" / "md.png"}), 2u);
  for (const auto& n : removed) EXPECT_FALSE(fs::exists(dir_ / n)) << n;
  for (const auto& n : kept) EXPECT_TRUE(fs::exists(dir_ / n)) << n;
  // Under a folder: any name, the same rule.
  EXPECT_EQ(remove_stale_temporaries_under(dir_), 1u);
  EXPECT_FALSE(fs::exists(dir_ / (".other.txt.tmp-" + dead + "-5")));
  EXPECT_TRUE(fs::exists(dir_ / (".report.json.tmp-" + self + "-3")));
  EXPECT_TRUE(fs::exists(dir_ / ".report.json.tmp-1-4"));
}

TEST_F(IoTest, ExrRoundTripIsBitExact) {
  const int w = 7, h = 5;  // odd sizes catch stride mistakes
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<ExrChannel> written{{"lit.sm", {}}, {"m_a", {}}, {"depth.eye", {}}};
  for (int i = 0; i < w * h; ++i) {
    written[0].data.push_back(float(i % 2));
    written[1].data.push_back(std::nextafter(1.0f + float(i) / 3.0f, 2.0f));
    written[2].data.push_back(float(i) * 1e-30f);  // denormals and tiny values
  }
  written[1].data[3] = inf;
  written[1].data[4] = -inf;
  written[1].data[5] = std::numeric_limits<float>::quiet_NaN();
  written[2].data[6] = std::numeric_limits<float>::max();

  const fs::path path = dir_ / "frame.exr";
  write_exr(path, w, h, written);
  EXPECT_EQ(files_in_dir(), std::vector<std::string>{"frame.exr"});

  int rw = 0, rh = 0;
  const std::vector<ExrChannel> read = read_exr(path, rw, rh);
  EXPECT_EQ(rw, w);
  EXPECT_EQ(rh, h);
  ASSERT_EQ(read.size(), written.size());
  for (const ExrChannel& original : written) {
    const auto found = std::find_if(read.begin(), read.end(),
                                    [&](const ExrChannel& c) { return c.name == original.name; });
    ASSERT_NE(found, read.end()) << original.name;
    ASSERT_EQ(found->data.size(), original.data.size());
    for (size_t i = 0; i < original.data.size(); ++i) {
      EXPECT_EQ(std::bit_cast<uint32_t>(found->data[i]), std::bit_cast<uint32_t>(original.data[i]))
          << original.name << " pixel " << i;
    }
  }
}

TEST_F(IoTest, ExrRejectsSizeMismatchAndWritesNothing) {
  const fs::path path = dir_ / "bad.exr";
  std::vector<ExrChannel> channels{{"m_a", std::vector<float>(11)}};
  try {
    write_exr(path, 4, 3, channels);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("m_a"), std::string::npos) << message;
    EXPECT_NE(message.find("11"), std::string::npos) << message;
    EXPECT_NE(message.find("12"), std::string::npos) << message;
  }
  EXPECT_TRUE(files_in_dir().empty());
}

TEST_F(IoTest, ExrRejectsBadChannelSetsAndSizes) {
  const fs::path path = dir_ / "bad.exr";
  std::vector<ExrChannel> duplicate{{"a", std::vector<float>(4)}, {"a", std::vector<float>(4)}};
  EXPECT_THROW(write_exr(path, 2, 2, duplicate), InputError);
  std::vector<ExrChannel> unnamed{{"", std::vector<float>(4)}};
  EXPECT_THROW(write_exr(path, 2, 2, unnamed), InputError);
  std::vector<ExrChannel> empty_image{{"a", {}}};
  EXPECT_THROW(write_exr(path, 0, 0, empty_image), InputError);
  EXPECT_TRUE(files_in_dir().empty());
}

TEST_F(IoTest, ReadExrRejectsMissingAndCorruptFiles) {
  int w = 0, h = 0;
  EXPECT_THROW(read_exr(dir_ / "missing.exr", w, h), InputError);
  const fs::path corrupt = dir_ / "corrupt.exr";
  std::ofstream(corrupt) << "not an exr file";
  try {
    read_exr(corrupt, w, h);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.exr"), std::string::npos) << e.what();
  }
}

TEST_F(IoTest, PngIsWrittenAndReadsBack) {
  const int w = 5, h = 3;
  std::vector<uint8_t> rgb;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      rgb.push_back(uint8_t(40 * x));
      rgb.push_back(uint8_t(80 * y));
      rgb.push_back(uint8_t(x == y ? 255 : 7));
    }
  }
  const fs::path path = dir_ / "preview.png";
  write_png_rgb(path, w, h, rgb);
  EXPECT_EQ(files_in_dir(), std::vector<std::string>{"preview.png"});

  int rw = 0, rh = 0, components = 0;
  uint8_t* pixels = stbi_load(path.c_str(), &rw, &rh, &components, 3);
  ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
  EXPECT_EQ(rw, w);
  EXPECT_EQ(rh, h);
  EXPECT_EQ(components, 3);
  const std::vector<uint8_t> read(pixels, pixels + size_t(w) * h * 3);
  stbi_image_free(pixels);
  EXPECT_EQ(read, rgb);
}

// Noise does not compress: its data spans several IDAT chunks (the writer cuts them at 1 MiB),
// and flat runs and one-pixel rows must read back as well.
TEST_F(IoTest, PngReadsBackAcrossSeveralDataChunks) {
  for (const auto& [w, h] : {std::pair{1024, 1000}, std::pair{1, 1}, std::pair{3000, 1}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    std::vector<uint8_t> rgb(size_t(w) * size_t(h) * 3);
    uint32_t state = 12345;
    for (size_t i = 0; i < rgb.size(); ++i) {
      state = state * 1664525u + 1013904223u;
      // Noise in the top half, flat colour below.
      rgb[i] = i < rgb.size() / 2 ? uint8_t(state >> 24) : uint8_t(i % 3 * 100);
    }
    const fs::path path = dir_ / "noise.png";
    write_png_rgb(path, w, h, rgb);
    int rw = 0, rh = 0, components = 0;
    uint8_t* pixels = stbi_load(path.c_str(), &rw, &rh, &components, 3);
    ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
    EXPECT_EQ(rw, w);
    EXPECT_EQ(rh, h);
    const std::vector<uint8_t> read(pixels, pixels + rgb.size());
    stbi_image_free(pixels);
    EXPECT_EQ(read, rgb);
  }
}

TEST_F(IoTest, PngRejectsSizeMismatch) {
  std::vector<uint8_t> rgb(5 * 3 * 3 - 1);
  EXPECT_THROW(write_png_rgb(dir_ / "p.png", 5, 3, rgb), InputError);
  EXPECT_THROW(write_png_rgb(dir_ / "p.png", 0, 3, {}), InputError);
  EXPECT_TRUE(files_in_dir().empty());
}

// Hue in degrees from sRGB bytes, the quantity that should fall from green (120) to red (0).
double hue_degrees(Rgb8 c) {
  const double r = c.r, g = c.g, b = c.b;
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
  if (hi == lo) return 0;
  double h = 0;
  if (hi == r) {
    h = 60 * std::fmod((g - b) / (hi - lo), 6.0);
  } else if (hi == g) {
    h = 60 * ((b - r) / (hi - lo) + 2);
  } else {
    h = 60 * ((r - g) / (hi - lo) + 4);
  }
  return h < 0 ? h + 360 : h;
}

TEST(ColourMap, ErrorColourFixedPoints) {
  const Rgb8 green{0, 170, 0};
  const Rgb8 dark_red{110, 0, 0};
  EXPECT_EQ(error_colour(1.0), green);
  EXPECT_EQ(error_colour(0.25), green);  // oversampling is no aliasing
  EXPECT_EQ(error_colour(-std::numeric_limits<double>::infinity()), green);
  EXPECT_EQ(error_colour(11.0), dark_red);
  EXPECT_EQ(error_colour(1e9), dark_red);
  EXPECT_EQ(error_colour(std::numeric_limits<double>::infinity()), dark_red);
  EXPECT_EQ(error_colour(std::numeric_limits<double>::quiet_NaN()), kUndefinedColour);
  EXPECT_EQ(error_colour(3.5), (Rgb8{235, 220, 0}));  // yellow
  EXPECT_EQ(error_colour(6.0), (Rgb8{255, 140, 0}));  // orange
}

TEST(ColourMap, ErrorColourIsMonotone) {
  // Hue never rises (within 8-bit rounding) and, once the ramp is red, the value never rises.
  Rgb8 previous = error_colour(0.5);
  for (double m = 0.5; m <= 12.0; m += 0.001) {
    const Rgb8 c = error_colour(m);
    EXPECT_LE(hue_degrees(c), hue_degrees(previous) + 0.5) << "m = " << m;
    if (m >= 8.5) {
      EXPECT_LE(std::max({c.r, c.g, c.b}), std::max({previous.r, previous.g, previous.b}));
    }
    EXPECT_NE(c, kUndefinedColour);
    previous = c;
  }
  EXPECT_GT(hue_degrees(error_colour(2.0)), hue_degrees(error_colour(5.0)));
  EXPECT_GT(hue_degrees(error_colour(5.0)), hue_degrees(error_colour(8.0)));
}

TEST(ColourMap, MaskColours) {
  EXPECT_EQ(mask_colour(kMaskLit), (Rgb8{255, 255, 255}));
  EXPECT_EQ(mask_colour(kMaskShadowed), (Rgb8{64, 64, 64}));
  EXPECT_EQ(mask_colour(kMaskNoHit), (Rgb8{135, 206, 235}));
  EXPECT_EQ(mask_colour(7), kUndefinedColour);
}

TEST(ColourMap, MismatchColoursAreDistinct) {
  const Rgb8 lit_match = mismatch_colour(kMaskLit, kMaskLit, false);
  const Rgb8 shadow_match = mismatch_colour(kMaskShadowed, kMaskShadowed, true);
  const Rgb8 false_lit = mismatch_colour(kMaskShadowed, kMaskLit, false);
  const Rgb8 false_lit_edge = mismatch_colour(kMaskShadowed, kMaskLit, true);
  const Rgb8 false_shadow = mismatch_colour(kMaskLit, kMaskShadowed, false);
  const Rgb8 false_shadow_edge = mismatch_colour(kMaskLit, kMaskShadowed, true);
  const Rgb8 sky = mismatch_colour(kMaskNoHit, kMaskNoHit, false);
  const std::vector<Rgb8> all{lit_match,    shadow_match,      false_lit, false_lit_edge,
                              false_shadow, false_shadow_edge, sky,       kUndefinedColour};
  for (size_t i = 0; i < all.size(); ++i) {
    for (size_t j = i + 1; j < all.size(); ++j) EXPECT_NE(all[i], all[j]) << i << " " << j;
  }
  EXPECT_EQ(mismatch_colour(kMaskLit, kMaskLit, true), lit_match);  // edges only tint mismatches
  EXPECT_GT(false_lit.r, false_lit.b);
  EXPECT_GT(false_shadow.b, false_shadow.r);
  // Lighter tints near edges: every channel at least as bright.
  EXPECT_GE(false_lit_edge.g, false_lit.g);
  EXPECT_GE(false_shadow_edge.r, false_shadow.r);
  EXPECT_EQ(mismatch_colour(kMaskLit, kMaskNoHit, false), kUndefinedColour);
  EXPECT_EQ(mismatch_colour(kMaskNoHit, kMaskLit, false), kUndefinedColour);
  EXPECT_EQ(mismatch_colour(3, kMaskLit, false), kUndefinedColour);
}

}  // namespace
}  // namespace logpsm

#include <catch2/catch.hpp>

#include <gofresh/core/archive.hpp>
#include <gofresh/core/checksum.hpp>
#include <gofresh/core/rng_io.hpp>

#include "support/temp_dir.hpp"

using Catch::Matchers::Contains;
using gofresh::ByteReader;
using gofresh::ByteWriter;
using gofresh::IoError;

TEST_CASE("crc32 matches the standard check value", "[core][archive]") {
  CHECK(gofresh::crc32(std::string_view("123456789")) == 0xCBF43926U);
  CHECK(gofresh::crc32(std::string_view("")) == 0U);
  // Chunked computation equals one pass.
  const std::string text = "The quick brown fox jumps over the lazy dog, many times over.";
  const auto whole = gofresh::crc32(text);
  const auto part = gofresh::crc32(std::string_view(text).substr(13),
                                   gofresh::crc32(std::string_view(text).substr(0, 13)));
  CHECK(whole == part);
  CHECK(gofresh::crc32(std::string_view("The quick brown fox jumps over the lazy dog")) ==
        0x414FA339U);
}

TEST_CASE("archive: round trip of values, strings, matrices and engine state", "[core][archive]") {
  gofresh::test::TempDir dir;
  const auto path = dir / "a.bin";
  Eigen::MatrixXf m = Eigen::MatrixXf::Random(3, 5);
  Eigen::Matrix<std::int64_t, Eigen::Dynamic, Eigen::Dynamic> ints(2, 2);
  ints << 1, -2, 3, 1LL << 40;
  gofresh::Rng rng(3);
  (void)rng();
  ByteWriter out;
  out.write<std::int32_t>(-7);
  out.write<double>(0.25);
  out.write_string("hello");
  out.write_matrix(m);
  out.write_matrix(ints);
  gofresh::write_rng(out, rng);
  gofresh::write_archive(path, "test.kind", 2, out);

  auto archive = gofresh::read_archive(path, "test.kind", 3);
  CHECK(archive.version == 2);
  auto& in = archive.payload;
  CHECK(in.read<std::int32_t>("a") == -7);
  CHECK(in.read<double>("b") == 0.25);
  CHECK(in.read_string("c") == "hello");
  CHECK(in.read_matrix<float>("m") == m);
  CHECK(in.read_matrix<std::int64_t>("ints") == ints);
  CHECK(gofresh::read_rng(in, "rng") == rng);
  in.expect_end();
  // No temporary file is left behind.
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path()),
                      std::filesystem::directory_iterator()) == 1);
}

TEST_CASE("archive: bad files are rejected with the file and field named", "[core][archive]") {
  gofresh::test::TempDir dir;
  const auto path = dir / "p.bin";
  ByteWriter out;
  out.write_matrix(Eigen::MatrixXd::Ones(4, 4));
  gofresh::write_archive(path, "kind.a", 1, out);
  const std::string good = gofresh::read_file(path);

  auto write_bytes = [&](const std::string& bytes) { gofresh::write_file_atomic(path, bytes); };

  SECTION("wrong kind") {
    CHECK_THROWS_WITH(gofresh::read_archive(path, "kind.b", 1),
                      Contains(path.string()) && Contains("kind"));
  }
  SECTION("newer version") {
    gofresh::write_archive(path, "kind.a", 5, out);
    CHECK_THROWS_WITH(gofresh::read_archive(path, "kind.a", 1), Contains("version"));
  }
  SECTION("truncated") {
    for (std::size_t keep : {std::size_t{0}, std::size_t{5}, std::size_t{20}, good.size() - 1}) {
      write_bytes(good.substr(0, keep));
      CHECK_THROWS_AS(gofresh::read_archive(path, "kind.a", 1), IoError);
    }
  }
  SECTION("corrupted payload byte") {
    std::string bad = good;
    bad[bad.size() - 3] ^= 0x40;
    write_bytes(bad);
    CHECK_THROWS_WITH(gofresh::read_archive(path, "kind.a", 1), Contains("checksum"));
  }
  SECTION("not a gofresh file") {
    write_bytes("PK\x03\x04 something else entirely");
    CHECK_THROWS_WITH(gofresh::read_archive(path, "kind.a", 1), Contains("magic"));
  }
  SECTION("missing file") {
    CHECK_THROWS_WITH(gofresh::read_archive(dir / "nope.bin", "kind.a", 1), Contains("nope.bin"));
  }
  SECTION("reading past the payload or with the wrong type") {
    auto archive = gofresh::read_archive(path, "kind.a", 1);
    CHECK_THROWS_WITH(archive.payload.read_matrix<float>("weights"),
                      Contains("weights") && Contains("scalar type"));
  }
}

TEST_CASE("ByteReader: hostile shapes do not allocate or read out of bounds", "[core][archive]") {
  ByteWriter out;
  out.write<std::uint8_t>(2);  // double
  out.write<std::int64_t>(1LL << 40);
  out.write<std::int64_t>(1LL << 40);
  ByteReader in("mem", out.bytes());
  CHECK_THROWS_WITH(in.read_matrix<double>("huge"), Contains("runs past the end"));
  ByteWriter s;
  s.write<std::uint64_t>(~0ULL);
  ByteReader in2("mem", s.bytes());
  CHECK_THROWS_WITH(in2.read_string("name"), Contains("name"));
}

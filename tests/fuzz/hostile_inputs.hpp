// The regression corpus of hostile input files: every hole found in the readers of untrusted
// files (zip / npz, npy, OGBench datasets, CSV) becomes one entry here. make_corpus writes them
// out, the fuzz driver starts from them, and io_test checks that each is refused with the file
// named.
#pragma once

#include <gofresh/io/npy.hpp>
#include <gofresh/io/zip.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gofresh::test {

/// One hostile file: its name (the extension says which reader it is for) and its bytes.
struct HostileInput {
  std::string name;
  std::string bytes;
};

namespace detail {

inline void put32_at(std::string& s, std::size_t at, std::uint32_t v) {
  for (std::size_t k = 0; k < 4; ++k) s[at + k] = static_cast<char>((v >> (8 * k)) & 0xFF);
}

inline std::string npy_bytes(const std::string& header, const std::string& data = "") {
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(header.size() & 0xFF);
  out += static_cast<char>(header.size() >> 8);
  return out + header + data;
}

// A zip end record claiming zip64 (entry count 0xFFFF) in a file of `size` bytes, with a zip64
// locator before it where there is room for one.
inline std::string zip64_stub(std::size_t size) {
  std::string t(size, '\0');
  t.replace(size - 22, 4, "PK\x05\x06");
  t[size - 12] = t[size - 11] = '\xFF';
  if (size >= 42) t.replace(size - 42, 4, "PK\x06\x07");
  return t;
}

// A valid OGBench-style npz of a few states, for variants.
inline std::string small_dataset(bool compress) {
  const io::NpyArray obs = io::NpyArray::from_matrix(Matrix<float>::Constant(3, 6, 0.5f));
  const io::NpyArray act = io::NpyArray::from_matrix(Matrix<float>::Zero(2, 6));
  Eigen::Matrix<bool, 1, Eigen::Dynamic> term(6);
  term << false, false, true, false, false, true;
  return io::build_zip(
      {{"observations.npy", io::serialize_npy(obs)},
       {"actions.npy", io::serialize_npy(act)},
       {"terminals.npy", io::serialize_npy(io::NpyArray::from_matrix(term, true))}},
      compress);
}

// `zip` with its single member's declared uncompressed size set to `size` in both headers.
inline std::string declare_size(std::string zip, std::uint32_t size) {
  put32_at(zip, zip.find("PK\x03\x04") + 22, size);
  put32_at(zip, zip.find("PK\x01\x02") + 24, size);
  return zip;
}

}  // namespace detail

/// Every hostile input of the corpus.
[[nodiscard]] inline std::vector<HostileInput> hostile_inputs() {
  using detail::npy_bytes;
  std::vector<HostileInput> c;
  // Zip structure.
  c.push_back({"zip64-end-42-bytes.npz", detail::zip64_stub(42)});
  c.push_back({"zip64-end-46-bytes.npz", detail::zip64_stub(46)});
  c.push_back({"zip64-end-55-bytes.npz", detail::zip64_stub(55)});
  c.push_back({"end-record-only.npz", std::string("PK\x05\x06", 4) + std::string(18, '\0')});
  c.push_back({"not-a-zip.npz", std::string(100, 'x')});
  c.push_back({"empty.npz", ""});
  {
    std::string many = std::string("PK\x05\x06", 4) + std::string(18, '\0');
    many[8] = many[9] = many[10] = many[11] = '\x7F';  // 32,639 entries in 22 bytes
    c.push_back({"entry-count-past-the-end.npz", many});
  }
  // Members that declare more than their data holds or can inflate to.
  const std::string member(5000, 'a');
  c.push_back({"stored-declares-4-GiB.npz",
               detail::declare_size(io::build_zip({{"a.npy", member}}, false), 0xFFFFFFF0U)});
  c.push_back({"deflated-declares-4-GiB.npz",
               detail::declare_size(io::build_zip({{"a.npy", member}}, true), 0xFFFFFFF0U)});
  c.push_back({"deflated-declares-16-MiB.npz",
               detail::declare_size(io::build_zip({{"a.npy", member}}, true), 16U << 20)});
  {
    std::string z = detail::small_dataset(true);
    z[z.size() / 2] = static_cast<char>(z[z.size() / 2] ^ 0x5A);
    c.push_back({"flipped-byte.npz", z});
    const std::string whole = detail::small_dataset(false);
    for (const std::size_t cut :
         {std::size_t{10}, std::size_t{30}, whole.size() / 2, whole.size() - 23, whole.size() - 1})
      c.push_back({"truncated-" + std::to_string(cut) + ".npz", whole.substr(0, cut)});
  }
  // npy headers inside an npz.
  auto npz_of = [](const std::string& npy) {
    return io::build_zip({{"observations.npy", npy}}, false);
  };
  c.push_back({"npy-shape-2-pow-40.npz",
               npz_of(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': "
                                "(1099511627776, 3), }",
                                std::string(12, '\0')))});
  c.push_back({"npy-shape-overflow.npz",
               npz_of(npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': "
                                "(4294967296, 4294967296, 4294967296), }"))});
  c.push_back({"npy-shape-huge-literal.npz",
               npz_of(npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': "
                                "(99999999999999999999,), }"))});
  c.push_back({"npy-complex-dtype.npz",
               npz_of(npy_bytes("{'descr': '<c8', 'fortran_order': False, 'shape': (1,), }",
                                std::string(8, '\0')))});
  c.push_back({"npy-header-unterminated.npz", npz_of(npy_bytes("{'descr': '<f8'"))});
  c.push_back(
      {"npy-header-length-past-end.npz", npz_of(std::string("\x93NUMPY\x01\x00\xff\xff", 10))});
  c.push_back(
      {"npy-short-data.npz",
       npz_of(npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", "1234"))});
  {
    Matrix<float> obs = Matrix<float>::Zero(3, 4);
    obs(1, 2) = std::numeric_limits<float>::quiet_NaN();
    c.push_back(
        {"nan-observation.npz",
         io::build_zip({{"observations.npy", io::serialize_npy(io::NpyArray::from_matrix(obs))},
                        {"actions.npy", io::serialize_npy(io::NpyArray::from_matrix(
                                            Matrix<float>(Matrix<float>::Zero(1, 4))))},
                        {"terminals.npy", io::serialize_npy(io::NpyArray::from_matrix(
                                              Matrix<float>(Matrix<float>::Zero(1, 4)), true))}},
                       false)});
  }
  {
    // Every episode a single state: no transition to learn from.
    Matrix<float> term = Matrix<float>::Ones(1, 4);
    c.push_back({"single-state-episodes.npz",
                 io::build_zip(
                     {{"observations.npy", io::serialize_npy(io::NpyArray::from_matrix(
                                               Matrix<float>(Matrix<float>::Zero(3, 4))))},
                      {"actions.npy", io::serialize_npy(io::NpyArray::from_matrix(
                                          Matrix<float>(Matrix<float>::Zero(1, 4))))},
                      {"terminals.npy", io::serialize_npy(io::NpyArray::from_matrix(term, true))}},
                     false)});
  }
  // CSV goal files.
  c.push_back({"no-header.csv", "# only a comment\n\n"});
  c.push_back({"too-many-cells.csv", "x,y\n1,2\n3,4,5\n"});
  c.push_back({"nan-cell.csv", "x,y\n1,nan\n"});
  c.push_back({"empty-column-name.csv", "x,,y\n1,2,3\n"});
  c.push_back({"not-a-number.csv", "x,y\n1,2abc\n"});
  c.push_back({"missing-cell.csv", "x,y\n1\n"});
  c.push_back({"nul-bytes.csv", std::string("x,y\n1,\0\n", 8)});
  c.push_back({"binary.csv", detail::small_dataset(true)});
  c.push_back({"cr-only-bad-cell.csv", "x,y\r1,2\r3,four\r"});
  c.push_back({"bom-wall-goal.csv", "\xEF\xBB\xBFx,y\r\n12,-5\r\n"});
  c.push_back({"huge-cell.csv", "x,y\n1," + std::string(1 << 20, '9') + "x\n"});
  return c;
}

}  // namespace gofresh::test

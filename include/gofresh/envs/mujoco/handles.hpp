/// @file
/// RAII handles over MuJoCo's mjModel and mjData, and loading models from MJCF files or strings.
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "gofresh/core/config.hpp"

namespace gofresh::mujoco {

/// A compiled MuJoCo model, shared (read-only) by every simulation of it.
class Model {
 public:
  /// Parses and compiles an MJCF file.
  /// @throws IoError with MuJoCo's message and the file name.
  [[nodiscard]] static std::shared_ptr<const Model> from_file(const std::filesystem::path& path) {
    char error[1024] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    if (m == nullptr) throw IoError(cat(path.string(), ": MuJoCo: ", error));
    return std::shared_ptr<const Model>(new Model(m));
  }

  /// Parses and compiles MJCF text held in memory (through a virtual file system, so no file
  /// is written); `name` labels it in error messages.
  /// @throws IoError with MuJoCo's message and `name`.
  [[nodiscard]] static std::shared_ptr<const Model> from_string(std::string_view xml,
                                                                const std::string& name) {
    // mjVFS holds fixed arrays of file names (a few MB): keep it off the stack.
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const std::string file = "model.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), file.c_str(), static_cast<int>(xml.size())) != 0)
      throw IoError(cat(name, ": MuJoCo: cannot create a virtual file"));
    const int index = mj_findFileVFS(vfs.get(), file.c_str());
    std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[index]));
    char error[1024] = "";
    mjModel* m = mj_loadXML(file.c_str(), vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (m == nullptr) throw IoError(cat(name, ": MuJoCo: ", error));
    return std::shared_ptr<const Model>(new Model(m));
  }

  ~Model() { mj_deleteModel(model_); }
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  [[nodiscard]] const mjModel* get() const noexcept { return model_; }
  [[nodiscard]] const mjModel* operator->() const noexcept { return model_; }

  /// Id of a named object (mjOBJ_BODY, mjOBJ_JOINT, ...).
  /// @throws std::invalid_argument naming the missing object.
  [[nodiscard]] int id(mjtObj type, const char* name) const {
    const int i = mj_name2id(model_, type, name);
    GOFRESH_EXPECTS(i >= 0, cat("MuJoCo model: no object named '", name, "'"));
    return i;
  }

 private:
  explicit Model(mjModel* m) : model_(m) {}
  mjModel* model_;
};

/// Simulation state of a Model: one per thread or per environment. Copies are deep (they copy
/// the whole state), so environments holding a Data can be copied.
class Data {
 public:
  /// @throws std::runtime_error if MuJoCo cannot allocate the data.
  explicit Data(std::shared_ptr<const Model> model)
      : model_(std::move(model)), data_(mj_makeData(model_->get())) {
    if (data_ == nullptr) throw std::runtime_error("MuJoCo: mj_makeData failed");
  }
  Data(const Data& other)
      : model_(other.model_), data_(mj_copyData(nullptr, model_->get(), other.data_)) {
    if (data_ == nullptr) throw std::runtime_error("MuJoCo: mj_copyData failed");
  }
  Data& operator=(const Data& other) {
    if (this != &other) {
      Data copy(other);
      std::swap(model_, copy.model_);
      std::swap(data_, copy.data_);
    }
    return *this;
  }
  Data(Data&& other) noexcept : model_(std::move(other.model_)), data_(other.data_) {
    other.data_ = nullptr;
  }
  Data& operator=(Data&& other) noexcept {
    std::swap(model_, other.model_);
    std::swap(data_, other.data_);
    return *this;
  }
  ~Data() {
    if (data_ != nullptr) mj_deleteData(data_);
  }

  [[nodiscard]] mjData* get() noexcept { return data_; }
  [[nodiscard]] const mjData* get() const noexcept { return data_; }
  [[nodiscard]] mjData* operator->() noexcept { return data_; }
  [[nodiscard]] const mjData* operator->() const noexcept { return data_; }
  [[nodiscard]] const Model& model() const noexcept { return *model_; }
  [[nodiscard]] const std::shared_ptr<const Model>& shared_model() const noexcept { return model_; }

 private:
  std::shared_ptr<const Model> model_;
  mjData* data_;
};

}  // namespace gofresh::mujoco

#pragma once
// Component storage: one sparse set per component type (as in EnTT). `sparse` maps an entity
// index to a position in the dense arrays; components are packed, so iteration touches only
// entities that have the component. Removal swaps the last element into the hole (O(1)); the
// World defers removals while a query runs, so iteration order never changes under a query.
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace dx::ecs {

class PoolBase {
 public:
  virtual ~PoolBase() = default;
  virtual bool contains(uint32_t index) const = 0;
  virtual bool remove(uint32_t index) = 0;
  virtual size_t size() const = 0;
  // Entity indices in dense order.
  virtual std::span<const uint32_t> indices() const = 0;
};

template <class T>
class SparseSet final : public PoolBase {
 public:
  static constexpr uint32_t kAbsent = UINT32_MAX;

  bool contains(uint32_t index) const override {
    return index < sparse_.size() && sparse_[index] != kAbsent;
  }
  size_t size() const override { return dense_.size(); }
  std::span<const uint32_t> indices() const override { return dense_; }

  T* get(uint32_t index) { return contains(index) ? &data_[sparse_[index]] : nullptr; }
  const T* get(uint32_t index) const { return contains(index) ? &data_[sparse_[index]] : nullptr; }

  // Adds the component, or replaces the existing one.
  template <class... Args>
  T& emplace(uint32_t index, Args&&... args) {
    if (contains(index)) {
      T& slot = data_[sparse_[index]];
      slot = T(std::forward<Args>(args)...);
      return slot;
    }
    if (index >= sparse_.size()) sparse_.resize(size_t(index) + 1, kAbsent);
    sparse_[index] = static_cast<uint32_t>(dense_.size());
    dense_.push_back(index);
    data_.emplace_back(std::forward<Args>(args)...);
    return data_.back();
  }

  bool remove(uint32_t index) override {
    if (!contains(index)) return false;
    const uint32_t position = sparse_[index];
    const uint32_t last = static_cast<uint32_t>(dense_.size() - 1);
    if (position != last) {
      dense_[position] = dense_[last];
      data_[position] = std::move(data_[last]);
      sparse_[dense_[position]] = position;
    }
    dense_.pop_back();
    data_.pop_back();
    sparse_[index] = kAbsent;
    return true;
  }

 private:
  std::vector<uint32_t> sparse_;
  std::vector<uint32_t> dense_;
  std::vector<T> data_;
};

}  // namespace dx::ecs

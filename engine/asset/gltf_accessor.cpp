#include "deixis/asset/gltf_accessor.hpp"

#include <algorithm>
#include <cstring>

namespace dx::gltf_detail {
namespace {

// One component at `p` as a double. Normalized integers map to [0,1] (unsigned) or [-1,1]
// (signed, clamped at -1) as the glTF 2.0 spec says.
double component_value(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v; std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v = *p;
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v; std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v; std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      int32_t v; std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v; std::memcpy(&v, p, 4);
      return normalized ? v / 4294967295.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v; std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: {
      double v; std::memcpy(&v, p, 8);
      return v;
    }
  }
  return 0.0;
}

bool is_integer_type(int type) {
  return type == TINYGLTF_COMPONENT_TYPE_BYTE || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
         type == TINYGLTF_COMPONENT_TYPE_SHORT || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         type == TINYGLTF_COMPONENT_TYPE_INT || type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

// The bytes of bufferView `view_index`, checked against its buffer.
struct ByteRange {
  const uint8_t* data = nullptr;
  uint64_t size = 0;
  uint64_t stride = 0;  // byteStride as declared (0: tightly packed)
};

Result<ByteRange> view_bytes(const tinygltf::Model& model, int view_index, const std::string& what) {
  if (view_index < 0 || view_index >= static_cast<int>(model.bufferViews.size()))
    return make_error("{}: bufferView {} does not exist", what, view_index);
  const auto& view = model.bufferViews[view_index];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size()))
    return make_error("{}: bufferView {} refers to buffer {} that does not exist", what, view_index,
                      view.buffer);
  const auto& buffer = model.buffers[view.buffer].data;
  const uint64_t begin = view.byteOffset, length = view.byteLength;
  if (begin > buffer.size() || length > buffer.size() - begin)
    return make_error("{}: bufferView {} (offset {}, length {}) lies outside buffer {} ({} bytes)",
                      what, view_index, begin, length, view.buffer, buffer.size());
  return ByteRange{buffer.data() + begin, length, view.byteStride};
}

// Whether `count` elements of `element_size` bytes, `stride` apart, starting at `offset`, fit
// in `size` bytes. Written to avoid overflow for any count.
bool fits(uint64_t size, uint64_t offset, uint64_t count, uint64_t stride, uint64_t element_size) {
  if (count == 0) return offset <= size;
  if (offset > size || element_size > size - offset) return false;
  const uint64_t room = size - offset - element_size;  // bytes left after the first element
  return stride == 0 || (count - 1) <= room / stride;
}

struct Layout {
  int components = 0;
  int component_size = 0;
  uint64_t element_size = 0;
};

Result<Layout> layout_of(const tinygltf::Accessor& accessor, int components, const std::string& what) {
  const int declared = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(accessor.type));
  if (declared <= 0) return make_error("{}: accessor has an unknown type {}", what, accessor.type);
  if (declared != components)
    return make_error("{}: accessor has {} components per element, expected {}", what, declared,
                      components);
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(accessor.componentType));
  if (size <= 0)
    return make_error("{}: accessor has an unknown componentType {}", what, accessor.componentType);
  // Matrices of 1- and 2-byte components have padded columns; glTF uses them nowhere we read.
  if (components >= 4 && accessor.type >= TINYGLTF_TYPE_MAT2 && accessor.type <= TINYGLTF_TYPE_MAT4 &&
      accessor.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    return make_error("{}: matrix accessors must be float", what);
  return Layout{components, size, uint64_t(components) * uint64_t(size)};
}

template <class T, class Convert>
Result<std::vector<T>> read_accessor(const tinygltf::Model& model, int index, int components,
                                     const std::string& what, const AccessorLimits& limits,
                                     Convert convert) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size()))
    return make_error("{}: accessor {} does not exist", what, index);
  const auto& accessor = model.accessors[index];
  const std::string where = fmt::format("{} (accessor {})", what, index);
  auto layout = layout_of(accessor, components, where);
  if (!layout) return layout.error();
  const uint64_t count = accessor.count;
  const uint64_t element_size = layout->element_size;
  const int type = accessor.componentType;

  std::vector<T> out;
  if (accessor.bufferView >= 0) {
    auto bytes = view_bytes(model, accessor.bufferView, where);
    if (!bytes) return bytes.error();
    const uint64_t stride = bytes->stride ? bytes->stride : element_size;
    if (stride < element_size)
      return make_error("{}: byteStride {} is smaller than the element size {}", where, stride, element_size);
    if (!fits(bytes->size, accessor.byteOffset, count, stride, element_size))
      return make_error("{}: {} elements of {} bytes (stride {}, offset {}) overrun bufferView {} ({} bytes)",
                        where, count, element_size, stride, accessor.byteOffset, accessor.bufferView,
                        bytes->size);
    out.resize(count * components);
    const uint8_t* base = bytes->data + accessor.byteOffset;
    for (uint64_t e = 0; e < count; ++e) {
      const uint8_t* element = base + e * stride;
      for (int c = 0; c < components; ++c)
        out[e * components + c] = convert(element + c * layout->component_size, type, accessor.normalized);
    }
  } else {
    // No bufferView: zeros, unless sparse values replace some of them.
    if (count > limits.max_bytes_without_data / element_size)
      return make_error("{}: {} elements without a bufferView exceed the limit of {} bytes", where, count,
                        limits.max_bytes_without_data);
    out.assign(count * components, T{});
  }

  if (accessor.sparse.isSparse) {
    const int64_t sparse_count = accessor.sparse.count;
    if (sparse_count < 1 || uint64_t(sparse_count) > count)
      return make_error("{}: sparse count {} is not in [1, {}]", where, sparse_count, count);
    const int index_type = accessor.sparse.indices.componentType;
    if (index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT && index_type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      return make_error("{}: sparse indices have componentType {}, not an unsigned integer", where, index_type);
    const int index_size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(index_type));
    auto index_bytes = view_bytes(model, accessor.sparse.indices.bufferView, where + " sparse indices");
    if (!index_bytes) return index_bytes.error();
    auto value_bytes = view_bytes(model, accessor.sparse.values.bufferView, where + " sparse values");
    if (!value_bytes) return value_bytes.error();
    const int64_t index_offset = accessor.sparse.indices.byteOffset;
    const int64_t value_offset = accessor.sparse.values.byteOffset;
    if (index_offset < 0 || value_offset < 0 ||
        !fits(index_bytes->size, index_offset, sparse_count, index_size, index_size) ||
        !fits(value_bytes->size, value_offset, sparse_count, element_size, element_size))
      return make_error("{}: sparse indices or values overrun their bufferViews", where);
    for (int64_t s = 0; s < sparse_count; ++s) {
      const uint64_t target = static_cast<uint64_t>(
          component_value(index_bytes->data + index_offset + s * index_size, index_type, false));
      if (target >= count)
        return make_error("{}: sparse index {} is out of range ({} elements)", where, target, count);
      const uint8_t* element = value_bytes->data + value_offset + s * element_size;
      for (int c = 0; c < components; ++c)
        out[target * components + c] = convert(element + c * layout->component_size, type, accessor.normalized);
    }
  }
  return out;
}

}  // namespace

Result<std::vector<float>> read_floats(const tinygltf::Model& model, int index, int components,
                                       const std::string& what, const AccessorLimits& limits) {
  return read_accessor<float>(model, index, components, what, limits,
                              [](const uint8_t* p, int type, bool normalized) {
                                return static_cast<float>(component_value(p, type, normalized));
                              });
}

Result<std::vector<uint32_t>> read_uints(const tinygltf::Model& model, int index, int components,
                                         const std::string& what, const AccessorLimits& limits) {
  if (index >= 0 && index < static_cast<int>(model.accessors.size()) &&
      !is_integer_type(model.accessors[index].componentType))
    return make_error("{} (accessor {}): componentType {} is not an integer type", what, index,
                      model.accessors[index].componentType);
  return read_accessor<uint32_t>(model, index, components, what, limits,
                                 [](const uint8_t* p, int type, bool) {
                                   const double v = component_value(p, type, false);
                                   return v < 0 ? 0xFFFFFFFFu : static_cast<uint32_t>(v);
                                 });
}

}  // namespace dx::gltf_detail

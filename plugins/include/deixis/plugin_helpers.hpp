// Plugin-side helpers for the C ABI (plugin.h): C++ only, header-only, no host code. They take
// the negotiation and operation boilerplate off every plugin:
//
//   struct Scale {                                   // one operation
//     static constexpr const char* name = "fixture.scale";
//     static constexpr uint32_t version = 1;
//     using Args = ScaleArgs;                        // both start with struct_size
//     using Results = ScaleResults;
//     static dx_result run(void* user_data, const Args& args, Results& results, std::string& error);
//   };
//   dx_result init(const dx_host_info* info, void** state, char* error, size_t capacity) {
//     dx::plugin::Host host;
//     if (dx_result r = host.connect(info, error, capacity); r != DX_OK) return r;
//     return host.add<Scale>(nullptr, error, capacity);
//   }
//   extern "C" DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request* request,
//                                                             dx_plugin_info* info) {
//     return dx::plugin::negotiate(request, info, {DX_PLUGIN_KIND_ANIMATION, "fixture", "1.0", init, nullptr});
//   }
//
// dx::plugin::invoke<Op> (the dx_operation_fn registered by add<Op>) checks the args and results
// pointers and struct sizes (at least Op::min_args_size / Op::min_results_size when the
// operation defines them, else sizeof) and catches every exception. The reason written into
// `error` does not repeat the operation's name ("factor must be >= 0"): whoever calls names
// what it called, once (PluginHost::invoke: "operation 'fixture.scale': factor must be >= 0";
// a plugin calling another's operation prefixes its name the same way).
#ifndef DEIXIS_PLUGIN_HELPERS_HPP
#define DEIXIS_PLUGIN_HELPERS_HPP

#include <deixis/plugin.h>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <string_view>

namespace dx::plugin {

// Writes a one-line reason into a caller-owned buffer (truncated, always NUL-terminated).
inline void write_error(char* error, size_t capacity, std::string_view message) {
  if (error == nullptr || capacity == 0) return;
  std::snprintf(error, capacity, "%.*s", static_cast<int>(message.size()), message.data());
}

// What a plugin tells the host in negotiation.
struct Description {
  dx_plugin_kind kind = DX_PLUGIN_KIND_ANIMATION;
  const char* name = nullptr;     // static strings
  const char* version = nullptr;
  dx_result (*init)(const dx_host_info*, void**, char*, size_t) = nullptr;
  void (*shutdown)(void*) = nullptr;
  const dx_device_api* device = nullptr;  // device plugins only
  // The oldest ABI version the plugin speaks; it always speaks up to DX_ABI_VERSION.
  // 0: the kind's default: 1 for animation plugins (ABI 2 changed only the device part:
  // dx_plugin_info, dx_host_info and the host functions of operations are those of ABI 1),
  // DX_ABI_VERSION for device plugins (a device plugin that also speaks ABI 1 says so).
  uint32_t min_abi_version = 0;
};

// The oldest ABI version a plugin described by `d` speaks.
inline uint32_t min_abi_version(const Description& d) {
  if (d.min_abi_version != 0) return d.min_abi_version;
  return d.kind == DX_PLUGIN_KIND_ANIMATION ? 1u : DX_ABI_VERSION;
}

// The ABI version a plugin speaking [plugin_min, DX_ABI_VERSION] chooses from a host speaking
// [host_min, host_max]: the newest both speak, or 0 when there is none.
inline uint32_t choose_abi_version(uint32_t host_min, uint32_t host_max, uint32_t plugin_min) {
  const uint32_t high = host_max < DX_ABI_VERSION ? host_max : DX_ABI_VERSION;
  const uint32_t low = host_min > plugin_min ? host_min : plugin_min;
  return low <= high ? high : 0u;
}

// The whole of dx_plugin_negotiate: picks the newest ABI version the host and the plugin both
// speak. Without one it returns DX_ABI_MISMATCH and leaves DX_ABI_VERSION in
// info->abi_version, so the host can say "host speaks 3..3, plugin asks for 2".
inline dx_result negotiate(const dx_negotiate_request* request, dx_plugin_info* info, const Description& d) {
  if (request == nullptr || info == nullptr || request->struct_size < sizeof(dx_negotiate_request) ||
      info->struct_size < sizeof(dx_plugin_info))
    return DX_INVALID_ARGUMENT;
  const uint32_t chosen = choose_abi_version(request->min_abi_version, request->max_abi_version, min_abi_version(d));
  info->abi_version = chosen != 0 ? chosen : DX_ABI_VERSION;  // the version wanted, also when refused
  if (chosen == 0) return DX_ABI_MISMATCH;
  info->kind = d.kind;
  info->name = d.name;
  info->version = d.version;
  info->init = d.init;
  info->shutdown = d.shutdown;
  info->device = d.device;
  return DX_OK;
}

template <typename Op>
constexpr size_t min_args_size() {
  if constexpr (requires { Op::min_args_size; }) return Op::min_args_size;
  else return sizeof(typename Op::Args);
}
template <typename Op>
constexpr size_t min_results_size() {
  if constexpr (requires { Op::min_results_size; }) return Op::min_results_size;
  else return sizeof(typename Op::Results);
}

// The dx_operation_fn of operation Op (see the top of this file).
template <typename Op>
dx_result invoke(void* user_data, const void* args_ptr, void* results_ptr, char* error, size_t capacity) {
  const auto* args = static_cast<const typename Op::Args*>(args_ptr);
  auto* results = static_cast<typename Op::Results*>(results_ptr);
  if (args == nullptr || args->struct_size < min_args_size<Op>()) {
    write_error(error, capacity, "args missing or struct_size too small");
    return DX_INVALID_ARGUMENT;
  }
  if (results == nullptr || results->struct_size < min_results_size<Op>()) {
    write_error(error, capacity, "results missing or struct_size too small");
    return DX_INVALID_ARGUMENT;
  }
  try {
    std::string message;
    const dx_result code = Op::run(user_data, *args, *results, message);
    if (code != DX_OK) write_error(error, capacity, message.empty() ? std::string_view("failed") : message);
    return code;
  } catch (const std::bad_alloc&) {
    write_error(error, capacity, "out of memory");
  } catch (const std::exception& e) {  // never across the ABI
    write_error(error, capacity, e.what());
  } catch (...) {
    write_error(error, capacity, "internal error");
  }
  return DX_ERROR;
}

// The host functions a plugin uses, looked up once in init.
struct Host {
  dx_host handle = nullptr;
  dx_log_fn log_fn = nullptr;
  dx_register_operation_fn register_fn = nullptr;
  dx_find_operation_fn find_fn = nullptr;

  // Fails (with a reason) when the host info is missing or has no dx_register_operation.
  dx_result connect(const dx_host_info* info, char* error, size_t capacity) {
    if (info == nullptr || info->struct_size < sizeof(dx_host_info) || info->get_host_proc == nullptr) {
      write_error(error, capacity, "host info missing or too small");
      return DX_INVALID_ARGUMENT;
    }
    handle = info->host;
    log_fn = reinterpret_cast<dx_log_fn>(info->get_host_proc("dx_log"));
    register_fn = reinterpret_cast<dx_register_operation_fn>(info->get_host_proc("dx_register_operation"));
    find_fn = reinterpret_cast<dx_find_operation_fn>(info->get_host_proc("dx_find_operation"));
    if (register_fn == nullptr) {
      write_error(error, capacity, "host has no dx_register_operation");
      return DX_ERROR;
    }
    return DX_OK;
  }

  // Registers operation Op with invoke<Op>; the reason names the operation.
  template <typename Op>
  dx_result add(void* user_data, char* error, size_t capacity) const {
    dx_operation_desc desc{};
    desc.struct_size = sizeof(desc);
    desc.name = Op::name;
    desc.version = Op::version;
    desc.invoke = &invoke<Op>;
    desc.user_data = user_data;
    const dx_result r = register_fn(handle, &desc);
    if (r != DX_OK) write_error(error, capacity, std::string("could not register operation ") + Op::name);
    return r;
  }

  // Another plugin's operation, looked up now (call it at call time: plugins come and go).
  // False when the host has no dx_find_operation or nobody registered `name`.
  bool find(const char* name, dx_operation_desc* out) const {
    if (find_fn == nullptr || out == nullptr) return false;
    out->struct_size = sizeof(dx_operation_desc);
    return find_fn(handle, name, out) == DX_OK;
  }

  void log(dx_log_level level, const char* message) const {
    if (log_fn != nullptr) log_fn(handle, level, message);
  }
};

// The init of a plugin whose operations keep no state (ik, mirror, retarget): connects to the
// host and registers each of Ops with no user data; *out_state is null.
//   return dx::plugin::negotiate(request, info, {kind, "ik", "1.0.0", dx::plugin::init_stateless<IkArm>, nullptr});
template <typename... Ops>
dx_result init_stateless(const dx_host_info* info, void** out_state, char* error, size_t capacity) {
  Host host;
  if (dx_result r = host.connect(info, error, capacity); r != DX_OK) return r;
  if (out_state) *out_state = nullptr;
  dx_result r = DX_OK;
  ((r = r == DX_OK ? host.add<Ops>(nullptr, error, capacity) : r), ...);
  return r;
}

}  // namespace dx::plugin

#endif  // DEIXIS_PLUGIN_HELPERS_HPP

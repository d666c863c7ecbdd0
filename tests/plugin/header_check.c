/* Compiles plugins/include/deixis/plugin.h as C99 with -pedantic -Werror. */
#include <deixis/plugin.h>

static dx_result check_negotiate(const dx_negotiate_request* request, dx_plugin_info* info) {
  (void)request;
  info->abi_version = DX_ABI_VERSION;
  return DX_OK;
}

dx_plugin_negotiate_fn deixis_header_check_entry = check_negotiate;

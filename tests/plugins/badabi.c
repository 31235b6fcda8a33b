/* A plugin that claims another ABI version: the host must refuse it. */
#include "scripts/host/plugin_abi.h"

int glcave_plugin_entry(const glcave_host_services* services, glcave_plugin_info* info, char* error,
                        int error_size) {
  (void)services, (void)error, (void)error_size;
  info->abi_version = 99;
  info->name = "badabi";
  info->version = "0";
  info->functions = 0;
  return 0;
}

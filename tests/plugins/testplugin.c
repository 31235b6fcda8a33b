/* A small glcave-host plugin for the tests: arithmetic, a string, a counter in the plugin's
 * state, an error that reaches the script as an exception, and a GL query. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "scripts/host/plugin_abi.h"

static const glcave_host_services* host;
static int counter;

static void add(glcave_js_call* call, void* state) {
  (void)state;
  if (host->arg_count(call) != 2) {
    host->raise_error(call, "add(a, b) takes two numbers");
    return;
  }
  double a = host->arg_number(call, 0), b = host->arg_number(call, 1);
  if (isnan(a) || isnan(b)) {
    host->raise_error(call, "add(a, b): arguments must be numbers");
    return;
  }
  host->return_number(call, a + b);
}

static void greet(glcave_js_call* call, void* state) {
  (void)state;
  const char* who = host->arg_string(call, 0);
  char buf[128];
  snprintf(buf, sizeof buf, "hello, %s", who ? who : "nobody");
  host->return_string(call, buf);
}

static void count(glcave_js_call* call, void* state) {
  int* c = (int*)state;
  host->return_number(call, ++*c);
}

static void fail(glcave_js_call* call, void* state) {
  (void)state;
  host->raise_error(call, "testplugin: fail() was called");
}

static void has_gl(glcave_js_call* call, void* state) {
  (void)state;
  host->return_number(call, host->gl_get_proc_address("glClear") != NULL ? 1 : 0);
}

static const glcave_plugin_function functions[] = {
    {"add", add}, {"greet", greet}, {"count", count}, {"fail", fail}, {"hasGl", has_gl}, {0, 0}};

int glcave_plugin_entry(const glcave_host_services* services, glcave_plugin_info* info, char* error,
                        int error_size) {
  if (services->abi_version != GLCAVE_PLUGIN_ABI_VERSION) {
    snprintf(error, (size_t)error_size, "host ABI %d, plugin ABI %d", services->abi_version,
             GLCAVE_PLUGIN_ABI_VERSION);
    return 1;
  }
  host = services;
  info->abi_version = GLCAVE_PLUGIN_ABI_VERSION;
  info->name = "testplugin";
  info->version = "1.0";
  info->functions = functions;
  info->state = &counter;
  info->shutdown = 0;
  host->log("testplugin", "loaded");
  return 0;
}

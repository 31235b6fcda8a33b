/* The glcave-host plugin ABI (version 1): a plugin is a shared library
 * libglcave_<name>.so exporting one C function, glcave_plugin_entry. The host hands it
 * its services; the plugin fills in who it is and the functions its JavaScript object
 * exports. No JavaScript engine types cross this boundary, so plugins do not depend on
 * the engine the host embeds. C only, so a plugin may be written in C or C++. */
#ifndef GLCAVE_PLUGIN_ABI_H
#define GLCAVE_PLUGIN_ABI_H

#ifdef __cplusplus
extern "C" {
#endif

#define GLCAVE_PLUGIN_ABI_VERSION 1

/* One call from JavaScript into a plugin function: read the arguments, set a result or
 * raise an error (which reaches the script as an exception). */
typedef struct glcave_js_call glcave_js_call;

typedef struct glcave_host_services {
  int abi_version; /* GLCAVE_PLUGIN_ABI_VERSION of the host */
  /* Logging, one line, with the plugin's name in front. */
  void (*log)(const char* plugin, const char* message);
  /* GL entry points of the host's context (NULL when the host has no GL). */
  void* (*gl_get_proc_address)(const char* name);
  /* Arguments of a call. */
  int (*arg_count)(glcave_js_call* call);
  double (*arg_number)(glcave_js_call* call, int index);      /* NaN if not a number */
  const char* (*arg_string)(glcave_js_call* call, int index); /* NULL if not a string */
  /* Results (the last one set wins; none set: undefined). */
  void (*return_number)(glcave_js_call* call, double value);
  void (*return_string)(glcave_js_call* call, const char* value);
  /* Makes the call throw Error(message) in the script once the function returns. */
  void (*raise_error)(glcave_js_call* call, const char* message);
} glcave_host_services;

typedef void (*glcave_plugin_fn)(glcave_js_call* call, void* plugin_state);

typedef struct glcave_plugin_function {
  const char* name; /* property name on the plugin's JS object */
  glcave_plugin_fn fn;
} glcave_plugin_function;

typedef struct glcave_plugin_info {
  int abi_version;  /* must equal the host's GLCAVE_PLUGIN_ABI_VERSION */
  const char* name; /* e.g. "vlf" */
  const char* version;
  const glcave_plugin_function* functions; /* terminated by {NULL, NULL} */
  void* state;                             /* passed back to every function */
  void (*shutdown)(void* state);           /* may be NULL */
} glcave_plugin_info;

/* Returns 0 and fills *info on success; non-zero with a one-line reason in error[0..255]. */
typedef int (*glcave_plugin_entry_fn)(const glcave_host_services* host, glcave_plugin_info* info,
                                      char* error, int error_size);
#define GLCAVE_PLUGIN_ENTRY "glcave_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif

/* A shared library without the plugin entry point: the host must refuse it. */
int glcave_not_a_plugin(void) {
  return 42;
}

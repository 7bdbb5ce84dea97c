/* no_dlclose.c — preloaded into every test process of the ASan + UBSan build (tests/asan/asan.cmake).
 *
 * The Vulkan loader dlcloses the drivers and layers it probed (lavapipe, the Intel and AMD drivers that
 * find no device, the validation layer) when the instance is destroyed. LeakSanitizer reports at exit, when
 * their code is gone: the allocation stacks of what they keep for the life of the process end in
 * "<unknown module>" and no suppression (lsan.supp, by library) can match them. Keeping every library
 * mapped makes those stacks symbolizable, so only the drivers' own allocations are suppressed. Test code.
 */
int dlclose(void* handle) {
  (void)handle;
  return 0;
}

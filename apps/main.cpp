// logpsm CLI entry point (placeholder while the subcommands are built).
#include <cstdio>
int main() {
  std::puts("logpsm");
  return 0;
}

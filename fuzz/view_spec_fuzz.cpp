// libFuzzer target for the view/light JSON specs (include/logpsm/scene/view_spec.h): parses the
// input, then resolves the view and the light against the plane-poles default view, as the CLI
// does. The only acceptable failure is InputError; anything else (another exception, a sanitizer
// error, a crash) is a finding. A resolved view and light must also pass their own validation.
#include "logpsm/core/error.h"
#include "logpsm/scene/procedural.h"
#include "logpsm/scene/view_spec.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  static const logpsm::View fallback = logpsm::default_view("plane-poles");
  static const logpsm::Light fallback_light;
  try {
    const logpsm::ViewLightSpec spec = logpsm::parse_view_light_json_text(text, "fuzz.json");
    // Flags over the file, as the CLI merges them (an empty override and the spec over itself).
    const logpsm::ViewLightSpec merged = logpsm::merge(spec, logpsm::ViewLightSpec{});
    const logpsm::View view = logpsm::resolve_view(merged, fallback);
    const logpsm::Light light = logpsm::resolve_light(merged, view, fallback_light);
    try {
      view.validate();
      light.validate();
    } catch (const logpsm::InputError&) {
      std::abort();  // resolve_* must not return what validate() refuses
    }
  } catch (const logpsm::InputError&) {
  }
  return 0;
}

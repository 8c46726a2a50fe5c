// The process's one headless OpenGL context (EGL on surfaceless Mesa: no display, no GPU needed),
// shared by every renderer in reldyn_plant. Created and made current on the first call, on the
// calling thread; render from that thread.
#pragma once

#include <string>

namespace reldyn::sim {

// Empty when the context is current, else one line saying what failed.
const std::string& headless_gl_error();

}  // namespace reldyn::sim

// The one place GL headers come in (private to engine/render): core and
// extension entry points straight from libOSMesa, which exports them all.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <string>

namespace jenga::gl {

// compiles and links a program; throws std::runtime_error with the GL log
GLuint make_program(const char* name, const char* vertex_src, const char* fragment_src);
// throws std::runtime_error naming `where` if GL reports an error
void check(const char* where);

}  // namespace jenga::gl

// Shaders embedded at build time from shaders/ (native/gpu/embed_shaders.cmake).
// Programs are linked from file names such as "gather.comp"; a shared "common.glsl" is
// prepended after the #version line of every stage, so struct layouts live in one place.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "gpu/gl_handles.h"

namespace rb::gpu {

const std::string& shader_source(const std::string& file_name);  // throws GpuError if unknown
// defines: lines inserted before common.glsl in every stage ("#define LIGHT_SHOTS 1\n").
Program make_program(const std::vector<std::string>& stage_files, const std::string& defines = "");  // throws with the info log

// glProgramUniform* by name; a name the linker optimised away is silently ignored (-1).
void set_uniform(const Program& p, const char* name, int v);
void set_uniform(const Program& p, const char* name, float v);
void set_uniform(const Program& p, const char* name, const glm::vec2& v);
void set_uniform(const Program& p, const char* name, const glm::ivec2& v);
void set_uniform(const Program& p, const char* name, const glm::vec3& v);
void set_uniform(const Program& p, const char* name, const glm::mat3& v);
void set_uniform(const Program& p, const char* name, const std::vector<glm::vec3>& v);  // vec3 array
void set_uniform(const Program& p, const char* name, const glm::mat4& v);

// Whether the current context has the GL extension `name`.
bool has_extension(const char* name);
// Defines that make list compaction use subgroup ballots (receiver_cull.comp SUBGROUP_LISTS)
// where the current context has GL_ARB_shader_ballot and GL_ARB_gpu_shader_int64 (llvmpipe
// and NVIDIA's driver do); empty elsewhere, for the shared-memory compaction.
std::string subgroup_list_defines();

// 2-D dispatch covering `items` invocations of a 1-D workgroup of `local` (x limit 65535).
void dispatch_1d(size_t items, int local);

}  // namespace rb::gpu

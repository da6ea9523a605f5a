#include "gpu/shader_library.h"

#include <algorithm>
#include <cstring>
#include <map>

#include "core/errors.h"

namespace rb::shaders {
struct Embedded {
    const char* name;
    const char* source;
};
extern const Embedded k_table[];
extern const std::size_t k_count;
}  // namespace rb::shaders

namespace rb::gpu {
namespace {

const std::map<std::string, std::string>& table() {
    static const std::map<std::string, std::string> t = [] {
        std::map<std::string, std::string> m;
        for (std::size_t i = 0; i < shaders::k_count; ++i) m[shaders::k_table[i].name] = shaders::k_table[i].source;
        return m;
    }();
    return t;
}

GLenum stage_of(const std::string& f) {
    auto ends = [&](const char* e) { return f.size() > 5 && f.compare(f.size() - 5, 5, e) == 0; };
    if (ends(".vert")) return GL_VERTEX_SHADER;
    if (ends(".frag")) return GL_FRAGMENT_SHADER;
    if (ends(".comp")) return GL_COMPUTE_SHADER;
    if (ends(".tesc")) return GL_TESS_CONTROL_SHADER;
    if (ends(".tese")) return GL_TESS_EVALUATION_SHADER;
    throw GpuError("make_program", "unknown shader stage of " + f);
}

// Inserts common.glsl right after the first line (#version) so line numbers stay readable.
std::string with_common(const std::string& src, const std::string& defines) {
    auto nl = src.find('\n');
    return src.substr(0, nl + 1) + defines + shader_source("common.glsl") + "\n#line 2\n" + src.substr(nl + 1);
}

GLuint compile(const std::string& file, const std::string& defines) {
    GLuint sh = glCreateShader(stage_of(file));
    std::string src = with_common(shader_source(file), defines);
    const char* p = src.c_str();
    glShaderSource(sh, 1, &p, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(sh, sizeof log, nullptr, log);
        glDeleteShader(sh);
        throw GpuError("glCompileShader(" + file + ")", log);
    }
    return sh;
}

}  // namespace

const std::string& shader_source(const std::string& file_name) {
    auto it = table().find(file_name);
    if (it == table().end()) throw GpuError("shader_source", "no embedded shader named " + file_name);
    return it->second;
}

Program make_program(const std::vector<std::string>& stage_files, const std::string& defines) {
    Program prog(glCreateProgram());
    std::vector<GLuint> shaders;
    try {
        for (const auto& f : stage_files) shaders.push_back(compile(f, defines));
    } catch (...) {
        for (GLuint s : shaders) glDeleteShader(s);
        throw;
    }
    for (GLuint s : shaders) glAttachShader(prog.id(), s);
    glLinkProgram(prog.id());
    for (GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(prog.id(), GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(prog.id(), sizeof log, nullptr, log);
        std::string names;
        for (const auto& f : stage_files) names += (names.empty() ? "" : "+") + f;
        throw GpuError("glLinkProgram(" + names + ")", log);
    }
    return prog;
}

void set_uniform(const Program& p, const char* name, int v) {
    glProgramUniform1i(p.id(), glGetUniformLocation(p.id(), name), v);
}
void set_uniform(const Program& p, const char* name, float v) {
    glProgramUniform1f(p.id(), glGetUniformLocation(p.id(), name), v);
}
void set_uniform(const Program& p, const char* name, const glm::vec2& v) {
    glProgramUniform2f(p.id(), glGetUniformLocation(p.id(), name), v.x, v.y);
}
void set_uniform(const Program& p, const char* name, const glm::ivec2& v) {
    glProgramUniform2i(p.id(), glGetUniformLocation(p.id(), name), v.x, v.y);
}
void set_uniform(const Program& p, const char* name, const glm::vec3& v) {
    glProgramUniform3f(p.id(), glGetUniformLocation(p.id(), name), v.x, v.y, v.z);
}
void set_uniform(const Program& p, const char* name, const glm::mat3& v) {
    glProgramUniformMatrix3fv(p.id(), glGetUniformLocation(p.id(), name), 1, GL_FALSE, &v[0][0]);
}
void set_uniform(const Program& p, const char* name, const std::vector<glm::vec3>& v) {
    if (!v.empty()) glProgramUniform3fv(p.id(), glGetUniformLocation(p.id(), name), GLsizei(v.size()), &v[0].x);
}
void set_uniform(const Program& p, const char* name, const glm::mat4& v) {
    glProgramUniformMatrix4fv(p.id(), glGetUniformLocation(p.id(), name), 1, GL_FALSE, &v[0][0]);
}

bool has_extension(const char* name) {
    GLint count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &count);
    for (GLint i = 0; i < count; ++i) {
        const char* ext = reinterpret_cast<const char*>(glGetStringi(GL_EXTENSIONS, GLuint(i)));
        if (ext && std::strcmp(ext, name) == 0) return true;
    }
    return false;
}

std::string subgroup_list_defines() {
    if (!has_extension("GL_ARB_shader_ballot") || !has_extension("GL_ARB_gpu_shader_int64")) return "";
    return "#extension GL_ARB_shader_ballot : require\n#extension GL_ARB_gpu_shader_int64 : require\n"
           "#define SUBGROUP_LISTS 1\n";
}

void dispatch_1d(size_t items, int local) {
    size_t groups = (items + local - 1) / local;
    if (groups == 0) return;
    GLuint gx = static_cast<GLuint>(std::min<size_t>(groups, 65535));
    GLuint gy = static_cast<GLuint>((groups + gx - 1) / gx);
    glDispatchCompute(gx, gy, 1);
}

}  // namespace rb::gpu

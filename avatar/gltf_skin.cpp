#include "avatar/gltf_skin.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace glcave::avatar {

namespace {

struct Trs {
  glm::vec3 t{0};
  glm::quat r{1, 0, 0, 0};
  glm::vec3 s{1};
  glm::mat4 matrix() const {
    return glm::translate(glm::mat4(1), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1), s);
  }
};

struct Channel {
  int node = 0;
  int path = 0;           // 0 translation, 1 rotation, 2 scale
  int interpolation = 0;  // 0 linear, 1 step, 2 cubic spline
  std::vector<float> times;
  std::vector<glm::vec4> values;  // xyz or quaternion xyzw
};

struct Animation {
  std::string name;
  float duration = 0;
  std::vector<Channel> channels;
};

// The accessor's elements as floats (normalised integers mapped to [0, 1]), checked
// against its buffer view and buffer.
bool readAccessor(const tinygltf::Model& m, int index, int want_components, std::vector<float>* out,
                  std::string* what) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size()))
    return *what = "accessor " + std::to_string(index) + " does not exist", false;
  const auto& a = m.accessors[static_cast<size_t>(index)];
  const int comps = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (comps != want_components || csize <= 0)
    return *what = "accessor " + std::to_string(index) + " has " + std::to_string(comps) +
                   " components, expected " + std::to_string(want_components),
           false;
  if (a.bufferView < 0 || a.bufferView >= static_cast<int>(m.bufferViews.size()))
    return *what = "accessor " + std::to_string(index) + " has no buffer view", false;
  const auto& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size()))
    return *what = "buffer view " + std::to_string(a.bufferView) + " names no buffer", false;
  const auto& buf = m.buffers[static_cast<size_t>(v.buffer)].data;
  const size_t elem = static_cast<size_t>(comps * csize);
  const size_t stride = v.byteStride ? v.byteStride : elem;
  const size_t need = a.count == 0 ? 0 : a.byteOffset + stride * (a.count - 1) + elem;
  if (need > v.byteLength || v.byteOffset + v.byteLength > buf.size())
    return *what = "accessor " + std::to_string(index) + " reaches past its buffer", false;
  out->resize(a.count * static_cast<size_t>(comps));
  const uint8_t* base = buf.data() + v.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < comps; ++c) {
      const uint8_t* p = base + i * stride + static_cast<size_t>(c * csize);
      float f = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&f, p, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          f = *p;
          if (a.normalized) f /= 255.f;
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t s;
          std::memcpy(&s, p, 2);
          f = s;
          if (a.normalized) f /= 65535.f;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t s;
          std::memcpy(&s, p, 4);
          f = static_cast<float>(s);
          break;
        }
        default:
          return *what = "accessor " + std::to_string(index) + " has an unsupported component type",
                 false;
      }
      (*out)[i * static_cast<size_t>(comps) + static_cast<size_t>(c)] = f;
    }
  return true;
}

glm::vec4 sample(const Channel& ch, float t) {
  const auto& ts = ch.times;
  const int stride = ch.interpolation == 2 ? 3 : 1;  // cubic: in-tangent, value, out-tangent
  auto value = [&](size_t k) {
    return ch.values[k * static_cast<size_t>(stride) + (stride == 3 ? 1 : 0)];
  };
  if (t <= ts.front()) return value(0);
  if (t >= ts.back()) return value(ts.size() - 1);
  const size_t k = static_cast<size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
  if (ch.interpolation == 1) return value(k);
  const float u = (t - ts[k]) / (ts[k + 1] - ts[k]);
  const glm::vec4 a = value(k), b = value(k + 1);
  if (ch.path == 1) {
    const glm::quat qa = glm::normalize(glm::quat(a.w, a.x, a.y, a.z));
    const glm::quat qb = glm::normalize(glm::quat(b.w, b.x, b.y, b.z));
    const glm::quat q = glm::slerp(qa, qb, u);
    return {q.x, q.y, q.z, q.w};
  }
  return a + u * (b - a);
}

}  // namespace

struct GltfCharacter::Impl {
  std::vector<int> parent;
  std::vector<Trs> rest, pose;
  std::vector<glm::mat4> global;
  std::vector<glm::mat4> inverse_bind;
  std::vector<std::string> node_names;
  std::vector<Animation> animations;
  struct Playing {
    int anim;
    float time = 0, weight = 0, target = 0, fade = 0;  // fade: weight change per second
    bool action = false;
    float delay_out = 0;
  };
  std::vector<Playing> playing;
};

GltfCharacter::GltfCharacter() : impl_(std::make_unique<Impl>()) {}
GltfCharacter::~GltfCharacter() = default;

namespace {

// Images go through tinygltf's stb_image; one that does not decode is left empty (the part
// is then drawn with its base colour and a warning), never a failed load.
bool tolerantImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
                   int req_w, int req_h, const unsigned char* bytes, int size, void* user) {
  std::string e;
  if (size > 0 && tinygltf::LoadImageData(image, index, &e, warn, req_w, req_h, bytes, size, user))
    return true;
  (void)err;
  image->image.clear();
  return true;
}

// A decoded glTF image as RGBA8, rows as stored (v = 0 first); nullptr when it has no pixels.
std::shared_ptr<const TextureImage> rgba8(const tinygltf::Image& im) {
  const int nc = im.component, bpc = im.bits == 16 ? 2 : 1;
  if (im.width <= 0 || im.height <= 0 || nc < 1 || nc > 4) return nullptr;
  const size_t n = static_cast<size_t>(im.width) * static_cast<size_t>(im.height);
  if (im.image.size() < n * static_cast<size_t>(nc * bpc)) return nullptr;
  auto t = std::make_shared<TextureImage>();
  t->width = im.width;
  t->height = im.height;
  t->rgba.resize(n * 4);
  for (size_t i = 0; i < n; ++i) {
    uint8_t c[4] = {0, 0, 0, 255};
    for (int k = 0; k < nc; ++k)  // the high byte of 16-bit channels (little-endian)
      c[k] = im.image[(i * static_cast<size_t>(nc) + static_cast<size_t>(k)) *
                          static_cast<size_t>(bpc) +
                      static_cast<size_t>(bpc - 1)];
    if (nc == 1 || nc == 2) {  // grey (and alpha)
      c[3] = nc == 2 ? c[1] : 255;
      c[1] = c[2] = c[0];
    }
    std::memcpy(&t->rgba[i * 4], c, 4);
  }
  return t;
}

}  // namespace

std::unique_ptr<GltfCharacter> GltfCharacter::load(const std::string& path, std::string* error) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(tolerantImage, nullptr);
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = path.size() > 4 && path.compare(path.size() - 4, 4, ".glb") == 0;
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  if (!ok) {
    std::string e = err.empty() ? "cannot parse" : err;
    std::replace(e.begin(), e.end(), '\n', ' ');
    if (e.size() > 160) e = e.substr(0, 160) + "...";  // tinygltf quotes whole data URIs
    *error = path + ": " + e;
    return nullptr;
  }
  auto fail = [&](const std::string& what) {
    *error = path + ": " + what;
    return nullptr;
  };
  if (m.skins.empty()) return fail("has no skin (glTF skins only; use LoadGltf for rigid meshes)");
  std::unique_ptr<GltfCharacter> c(new GltfCharacter());
  Impl& im = *c->impl_;
  const size_t nn = m.nodes.size();
  im.parent.assign(nn, -1);
  im.rest.resize(nn);
  im.node_names.resize(nn);
  for (size_t i = 0; i < nn; ++i) {
    const auto& n = m.nodes[i];
    im.node_names[i] = n.name.empty() ? "node" + std::to_string(i) : n.name;
    for (int ch : n.children) {
      if (ch < 0 || ch >= static_cast<int>(nn) || im.parent[static_cast<size_t>(ch)] != -1)
        return fail("node " + std::to_string(i) + " has a bad child " + std::to_string(ch));
      im.parent[static_cast<size_t>(ch)] = static_cast<int>(i);
    }
    Trs& r = im.rest[i];
    if (n.matrix.size() == 16) {
      glm::mat4 mm;
      for (int k = 0; k < 16; ++k)
        glm::value_ptr(mm)[k] = static_cast<float>(n.matrix[static_cast<size_t>(k)]);
      r.t = glm::vec3(mm[3]);
      r.s = {glm::length(glm::vec3(mm[0])), glm::length(glm::vec3(mm[1])),
             glm::length(glm::vec3(mm[2]))};
      r.r = glm::quat_cast(
          glm::mat3(glm::vec3(mm[0]) / r.s.x, glm::vec3(mm[1]) / r.s.y, glm::vec3(mm[2]) / r.s.z));
    }
    if (n.translation.size() == 3) r.t = {n.translation[0], n.translation[1], n.translation[2]};
    if (n.rotation.size() == 4)
      r.r = glm::normalize(
          glm::quat(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                    static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2])));
    if (n.scale.size() == 3) r.s = {n.scale[0], n.scale[1], n.scale[2]};
  }
  // A cycle in the hierarchy would loop forever in computeGlobals.
  for (size_t i = 0; i < nn; ++i) {
    int p = static_cast<int>(i);
    for (size_t steps = 0; p >= 0; ++steps, p = im.parent[static_cast<size_t>(p)])
      if (steps > nn) return fail("the node hierarchy has a cycle");
  }

  const auto& skin = m.skins[0];
  for (int j : skin.joints) {
    if (j < 0 || j >= static_cast<int>(nn)) return fail("skin 0 names node " + std::to_string(j));
    c->joints_.push_back(j);
  }
  std::string what;
  im.inverse_bind.assign(c->joints_.size(), glm::mat4(1));
  if (skin.inverseBindMatrices >= 0) {
    std::vector<float> ibm;
    if (!readAccessor(m, skin.inverseBindMatrices, 16, &ibm, &what)) return fail(what);
    if (ibm.size() / 16 < c->joints_.size())
      return fail("skin 0 has fewer inverse bind matrices than joints");
    for (size_t j = 0; j < c->joints_.size(); ++j)
      std::memcpy(glm::value_ptr(im.inverse_bind[j]), &ibm[16 * j], 64);
  }

  // Every triangle primitive of every node that uses skin 0.
  c->mesh_.bone_count = static_cast<int>(c->joints_.size());
  for (size_t ni = 0; ni < nn; ++ni) {
    const auto& node = m.nodes[ni];
    if (node.mesh < 0 || node.skin != 0) continue;
    if (node.mesh >= static_cast<int>(m.meshes.size())) return fail("node names a missing mesh");
    const auto& mesh = m.meshes[static_cast<size_t>(node.mesh)];
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const auto& prim = mesh.primitives[pi];
      const std::string where =
          "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(pi);
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) continue;
      if (prim.attributes.count("JOINTS_1") || prim.attributes.count("WEIGHTS_1"))
        return fail(
            where +
            " has JOINTS_1/WEIGHTS_1: more than 4 joints per vertex, the avatar supports 4");
      auto attr = [&](const char* name) {
        auto it = prim.attributes.find(name);
        return it == prim.attributes.end() ? -1 : it->second;
      };
      if (attr("POSITION") < 0 || attr("JOINTS_0") < 0 || attr("WEIGHTS_0") < 0)
        return fail(where + " lacks POSITION, JOINTS_0 or WEIGHTS_0");
      std::vector<float> pos, nor, uv, jnt, wgt;
      if (!readAccessor(m, attr("POSITION"), 3, &pos, &what) ||
          !readAccessor(m, attr("JOINTS_0"), 4, &jnt, &what) ||
          !readAccessor(m, attr("WEIGHTS_0"), 4, &wgt, &what) ||
          (attr("NORMAL") >= 0 && !readAccessor(m, attr("NORMAL"), 3, &nor, &what)) ||
          (attr("TEXCOORD_0") >= 0 && !readAccessor(m, attr("TEXCOORD_0"), 2, &uv, &what)))
        return fail(where + ": " + what);
      const size_t nv = pos.size() / 3;
      if (jnt.size() / 4 != nv || wgt.size() / 4 != nv || (!nor.empty() && nor.size() / 3 != nv) ||
          (!uv.empty() && uv.size() / 2 != nv))
        return fail(where + ": attributes have different vertex counts");
      const uint32_t base = static_cast<uint32_t>(c->mesh_.vertices.size());
      for (size_t v = 0; v < nv; ++v) {
        SkinVertex sv;
        sv.position = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
        if (!nor.empty()) sv.normal = {nor[3 * v], nor[3 * v + 1], nor[3 * v + 2]};
        if (!uv.empty()) sv.uv = {uv[2 * v], uv[2 * v + 1]};
        for (int k = 0; k < 4; ++k) {
          const float jf = jnt[4 * v + static_cast<size_t>(k)],
                      w = wgt[4 * v + static_cast<size_t>(k)];
          if (w != 0 && (jf < 0 || jf >= static_cast<float>(c->joints_.size())))
            return fail(where + ": vertex " + std::to_string(v) + " names joint " +
                        std::to_string(static_cast<int>(jf)) + ", the skin has " +
                        std::to_string(c->joints_.size()));
          sv.influences.bone[static_cast<size_t>(k)] = w != 0 ? static_cast<int>(jf) : 0;
          sv.influences.weight[static_cast<size_t>(k)] = w;
        }
        // Put the heaviest influence first: DQS pivots on it.
        auto& in = sv.influences;
        for (int k = 1; k < 4; ++k)
          if (in.weight[static_cast<size_t>(k)] > in.weight[0]) {
            std::swap(in.weight[0], in.weight[static_cast<size_t>(k)]);
            std::swap(in.bone[0], in.bone[static_cast<size_t>(k)]);
          }
        c->mesh_.vertices.push_back(sv);
      }
      SkinPart part;
      if (prim.indices >= 0) {
        std::vector<float> idx;
        if (!readAccessor(m, prim.indices, 1, &idx, &what)) return fail(where + ": " + what);
        for (float f : idx) {
          if (f < 0 || f >= static_cast<float>(nv))
            return fail(where + ": an index past its " + std::to_string(nv) + " vertices");
          part.indices.push_back(base + static_cast<uint32_t>(f));
        }
      } else {
        for (uint32_t v = 0; v < nv; ++v) part.indices.push_back(base + v);
      }
      part.indices.resize(part.indices.size() / 3 * 3);
      if (prim.material >= 0 && prim.material < static_cast<int>(m.materials.size())) {
        const auto& pbr = m.materials[static_cast<size_t>(prim.material)].pbrMetallicRoughness;
        const auto& f = pbr.baseColorFactor;
        if (f.size() == 4) part.diffuse = {f[0], f[1], f[2], f[3]};
        // The base-colour texture modulates the factor, as a Cal3D colour map does.
        const auto& bt = pbr.baseColorTexture;
        if (bt.index >= 0) {
          const std::string mat = "material " + std::to_string(prim.material);
          const tinygltf::Texture* tex = bt.index < static_cast<int>(m.textures.size())
                                             ? &m.textures[static_cast<size_t>(bt.index)]
                                             : nullptr;
          const tinygltf::Image* img =
              tex && tex->source >= 0 && tex->source < static_cast<int>(m.images.size())
                  ? &m.images[static_cast<size_t>(tex->source)]
                  : nullptr;
          const std::string name =
              !img ? ""
                   : (img->uri.empty() || img->uri.rfind("data:", 0) == 0 ? "embedded" : img->uri);
          std::string problem;
          if (!img)
            problem = mat + ": baseColorTexture names texture " + std::to_string(bt.index) +
                      ", which has no image";
          else if (bt.texCoord != 0)
            problem = mat + ": baseColorTexture reads TEXCOORD_" + std::to_string(bt.texCoord) +
                      "; the avatar reads TEXCOORD_0 only";
          else if (uv.empty())
            problem = where + " is textured but has no TEXCOORD_0";
          else if (!(part.image = rgba8(*img)))
            problem = "image " + std::to_string(tex->source) + " (" + name +
                      "): cannot read or decode it (missing, or not a PNG/JPEG/BMP/GIF)";
          if (!problem.empty())
            c->warnings_.push_back(problem + "; drawing with the base colour factor");
        }
      }
      if (nor.empty()) {  // smooth normals from the triangles
        for (size_t t = 0; t + 2 < part.indices.size(); t += 3) {
          auto& a = c->mesh_.vertices[part.indices[t]];
          auto& b = c->mesh_.vertices[part.indices[t + 1]];
          auto& d = c->mesh_.vertices[part.indices[t + 2]];
          const glm::vec3 n = glm::cross(b.position - a.position, d.position - a.position);
          for (auto* v : {&a, &b, &d})
            v->normal = (v->normal == glm::vec3(0, 0, 1) ? glm::vec3(0) : v->normal) + n;
        }
        for (uint32_t v = base; v < c->mesh_.vertices.size(); ++v) {
          auto& n = c->mesh_.vertices[v].normal;
          n = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 0, 1);
        }
      }
      c->mesh_.parts.push_back(std::move(part));
    }
  }
  if (c->mesh_.vertices.empty()) return fail("no triangle primitive uses skin 0");

  for (size_t ai = 0; ai < m.animations.size(); ++ai) {
    const auto& a = m.animations[ai];
    Animation an;
    an.name = a.name.empty() ? "animation" + std::to_string(ai) : a.name;
    for (const auto& ch : a.channels) {
      Channel out;
      if (ch.target_path == "translation")
        out.path = 0;
      else if (ch.target_path == "rotation")
        out.path = 1;
      else if (ch.target_path == "scale")
        out.path = 2;
      else
        continue;  // morph weights: not for skins
      if (ch.target_node < 0 || ch.target_node >= static_cast<int>(nn) || ch.sampler < 0 ||
          ch.sampler >= static_cast<int>(a.samplers.size()))
        return fail("animation " + std::to_string(ai) +
                    " has a channel with a bad node or sampler");
      out.node = ch.target_node;
      const auto& s = a.samplers[static_cast<size_t>(ch.sampler)];
      out.interpolation = s.interpolation == "STEP" ? 1 : s.interpolation == "CUBICSPLINE" ? 2 : 0;
      std::vector<float> vals;
      if (!readAccessor(m, s.input, 1, &out.times, &what) ||
          !readAccessor(m, s.output, out.path == 1 ? 4 : 3, &vals, &what))
        return fail("animation " + std::to_string(ai) + ": " + what);
      const size_t comps = out.path == 1 ? 4 : 3, per = out.interpolation == 2 ? 3 : 1;
      if (out.times.empty() || vals.size() != out.times.size() * comps * per)
        return fail("animation " + std::to_string(ai) + ": sampler input and output counts differ");
      if (!std::is_sorted(out.times.begin(), out.times.end()))
        return fail("animation " + std::to_string(ai) + ": key times are not increasing");
      for (size_t k = 0; k < vals.size(); k += comps)
        out.values.push_back({vals[k], vals[k + 1], vals[k + 2], comps == 4 ? vals[k + 3] : 0});
      an.duration = std::max(an.duration, out.times.back());
      an.channels.push_back(std::move(out));
    }
    im.animations.push_back(std::move(an));
  }
  im.pose = im.rest;
  c->computeGlobals();
  return c;
}

void GltfCharacter::computeGlobals() {
  Impl& im = *impl_;
  const size_t nn = im.pose.size();
  im.global.assign(nn, glm::mat4(1));
  std::vector<char> done(nn, 0);
  std::function<void(size_t)> visit = [&](size_t i) {
    if (done[i]) return;
    const int p = im.parent[i];
    glm::mat4 g = im.pose[i].matrix();
    if (p >= 0) {
      visit(static_cast<size_t>(p));
      g = im.global[static_cast<size_t>(p)] * g;
    }
    im.global[i] = g;
    done[i] = 1;
  };
  for (size_t i = 0; i < nn; ++i) visit(i);
}

std::string GltfCharacter::jointName(int j) const {
  return impl_->node_names[static_cast<size_t>(joints_[static_cast<size_t>(j)])];
}
int GltfCharacter::jointId(const std::string& name) const {
  for (size_t j = 0; j < joints_.size(); ++j)
    if (jointName(static_cast<int>(j)) == name) return static_cast<int>(j);
  return -1;
}

std::vector<std::string> GltfCharacter::animationNames() const {
  std::vector<std::string> out;
  for (const auto& a : impl_->animations) out.push_back(a.name);
  return out;
}
int GltfCharacter::animationId(const std::string& name) const {
  for (size_t i = 0; i < impl_->animations.size(); ++i)
    if (impl_->animations[i].name == name) return static_cast<int>(i);
  return -1;
}
float GltfCharacter::animationDuration(int id) const {
  return impl_->animations[static_cast<size_t>(id)].duration;
}

namespace {
std::string unknown(const std::string& name, const std::vector<std::string>& names) {
  std::string s = "no animation '" + name + "' (loaded:";
  for (const auto& n : names) s += " " + n;
  return s + (names.empty() ? " none)" : ")");
}
}  // namespace

bool GltfCharacter::blendCycle(const std::string& name, float weight, float delay,
                               std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknown(name, animationNames()), false;
  for (auto& p : impl_->playing)
    if (!p.action && p.anim == id) {
      p.target = weight;
      p.fade = delay > 0 ? std::fabs(weight - p.weight) / delay : 1e9f;
      return true;
    }
  Impl::Playing p;
  p.anim = id;
  p.target = weight;
  p.fade = delay > 0 ? weight / delay : 1e9f;
  impl_->playing.push_back(p);
  return true;
}

bool GltfCharacter::clearCycle(const std::string& name, float delay, std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknown(name, animationNames()), false;
  for (auto& p : impl_->playing)
    if (!p.action && p.anim == id) {
      p.target = 0;
      p.fade = delay > 0 ? p.weight / delay : 1e9f;
    }
  return true;
}

bool GltfCharacter::executeAction(const std::string& name, float delay_in, float delay_out,
                                  float weight, std::string* error) {
  const int id = animationId(name);
  if (id < 0) return *error = unknown(name, animationNames()), false;
  Impl::Playing p;
  p.anim = id;
  p.action = true;
  p.target = weight;
  p.fade = delay_in > 0 ? weight / delay_in : 1e9f;
  p.delay_out = delay_out;
  impl_->playing.push_back(p);
  return true;
}

void GltfCharacter::update(float dt) {
  Impl& im = *impl_;
  for (auto& p : im.playing) {
    p.time += dt;
    const float dur = im.animations[static_cast<size_t>(p.anim)].duration;
    if (p.action && dur - p.time <= p.delay_out && p.target > 0) {  // fade out at the end
      p.target = 0;
      p.fade = p.delay_out > 0 ? p.weight / p.delay_out : 1e9f;
    }
    if (p.weight < p.target)
      p.weight = std::min(p.target, p.weight + p.fade * dt);
    else if (p.weight > p.target)
      p.weight = std::max(p.target, p.weight - p.fade * dt);
  }
  im.playing.erase(
      std::remove_if(im.playing.begin(), im.playing.end(),
                     [&](const Impl::Playing& p) {
                       const float dur = im.animations[static_cast<size_t>(p.anim)].duration;
                       return (p.target == 0 && p.weight == 0) || (p.action && p.time > dur);
                     }),
      im.playing.end());
  // Cycles blend by weight over the rest pose; actions then blend over the cycles.
  im.pose = im.rest;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Trs> acc(im.pose.size());
    std::vector<glm::vec4> racc(im.pose.size(), glm::vec4(0));
    for (auto& t : acc) t.t = glm::vec3(0), t.s = glm::vec3(0);
    for (const auto& p : im.playing) {
      if (p.action != (pass == 1) || p.weight <= 0) continue;
      const auto& an = im.animations[static_cast<size_t>(p.anim)];
      const float t = an.duration > 0 ? (p.action ? std::min(p.time, an.duration)
                                                  : std::fmod(p.time, an.duration))
                                      : 0;
      for (const auto& ch : an.channels) {
        const glm::vec4 v = sample(ch, t);
        const size_t n = static_cast<size_t>(ch.node);
        if (ch.path == 1) {
          glm::vec4 q = glm::normalize(v);
          if (glm::dot(q, racc[n]) < 0) q = -q;
          racc[n] += p.weight * q;
        }
        if (ch.path == 0) acc[n].t += p.weight * glm::vec3(v);
        if (ch.path == 2) acc[n].s += p.weight * glm::vec3(v);
      }
    }
    // Per node and path: total weight of the animations that drive it.
    for (size_t n = 0; n < im.pose.size(); ++n) {
      float wt = 0, wr = 0, ws = 0;
      for (const auto& p : im.playing) {
        if (p.action != (pass == 1) || p.weight <= 0) continue;
        for (const auto& ch : im.animations[static_cast<size_t>(p.anim)].channels)
          if (static_cast<size_t>(ch.node) == n)
            (ch.path == 0 ? wt : ch.path == 1 ? wr : ws) += p.weight;
      }
      // Below a total weight of 1 the rest (pass 0) or the cycles (pass 1) fill in.
      Trs& out = im.pose[n];
      if (wt > 0) out.t = wt >= 1 ? acc[n].t / wt : acc[n].t + (1 - wt) * out.t;
      if (ws > 0) out.s = ws >= 1 ? acc[n].s / ws : acc[n].s + (1 - ws) * out.s;
      if (wr > 0) {
        glm::vec4 base(out.r.x, out.r.y, out.r.z, out.r.w);
        if (glm::dot(base, racc[n]) < 0) base = -base;
        const glm::vec4 q = wr >= 1 ? racc[n] : racc[n] + (1 - wr) * base;
        const glm::vec4 u = glm::normalize(q);
        out.r = glm::quat(u.w, u.x, u.y, u.z);
      }
    }
  }
  computeGlobals();
}

void GltfCharacter::poseAt(int id, float t) {
  Impl& im = *impl_;
  im.pose = im.rest;
  if (id >= 0)
    for (const auto& ch : im.animations[static_cast<size_t>(id)].channels) {
      const glm::vec4 v = sample(ch, t);
      Trs& out = im.pose[static_cast<size_t>(ch.node)];
      if (ch.path == 0) out.t = glm::vec3(v);
      if (ch.path == 1) out.r = glm::normalize(glm::quat(v.w, v.x, v.y, v.z));
      if (ch.path == 2) out.s = glm::vec3(v);
    }
  computeGlobals();
}

glm::quat GltfCharacter::nodeRotation(int node) const {
  return impl_->pose[static_cast<size_t>(node)].r;
}
glm::mat4 GltfCharacter::nodeGlobal(int node) const {
  return impl_->global[static_cast<size_t>(node)];
}

void GltfCharacter::setJointRotationLocal(int j, const glm::quat& q) {
  impl_->pose[static_cast<size_t>(jointNode(j))].r = glm::normalize(q);
  computeGlobals();
}

void GltfCharacter::setJointRotationAbsolute(int j, const glm::quat& q) {
  const int p = impl_->parent[static_cast<size_t>(jointNode(j))];
  const glm::quat parent = p >= 0 ? glm::quat_cast(glm::mat3(impl_->global[static_cast<size_t>(p)]))
                                  : glm::quat(1, 0, 0, 0);
  setJointRotationLocal(j, glm::inverse(parent) * q);
}

glm::quat GltfCharacter::boneRotationAbsolute(int j) const {
  const glm::mat3 m(nodeGlobal(jointNode(j)));
  return glm::normalize(
      glm::quat_cast(glm::mat3(glm::normalize(m[0]), glm::normalize(m[1]), glm::normalize(m[2]))));
}

void GltfCharacter::palette(std::vector<Mat3x4>* out) const {
  out->resize(joints_.size());
  for (size_t j = 0; j < joints_.size(); ++j)
    (*out)[j] =
        Mat3x4::fromMat4(impl_->global[static_cast<size_t>(joints_[j])] * impl_->inverse_bind[j]);
}

}  // namespace glcave::avatar

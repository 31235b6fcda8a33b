// Synthetic Cal3D characters written with libcal3d's own saver (CalSaver): a cylinder along
// +x made of a chain of bones with known, linearly blended weights around each joint, and a
// bending animation. The tests load them back through Cal3dCharacter; scenes use them too
// (the network figure's ~1K and ~10K vertex characters).
#pragma once

#include <string>

namespace glcave::avatar {

struct CylinderSpec {
  int bones = 2;    // a chain along +x, bone i starts at x = i * length / bones
  int around = 16;  // vertices per ring
  int rings = 20;   // segments along the length (rings + 1 vertex rings)
  float length = 2;
  float radius = 0.25f;
  float blend = 0.2f;       // half-width of the weight ramp around each joint, in model units
  float bend_degrees = 60;  // the animation bends every joint about +z by this, and back
  float duration = 2;       // seconds: 0 -> bend at duration/2 -> 0
  std::string texture;      // colour map file name the material names ("" for none)
};

// The weight bone `bone` has at distance x along the cylinder (what the file stores).
float cylinderWeight(const CylinderSpec& spec, int bone, float x);

// Writes DIR/NAME.{xsf,xmf,xaf,xrf} (xml) or .{csf,cmf,caf,crf} and DIR/NAME.cfg naming them.
// Returns false with *error.
bool writeCylinder(const std::string& dir, const std::string& name, const CylinderSpec& spec,
                   bool xml, std::string* error);

}  // namespace glcave::avatar

#pragma once
/// Helpers for building small analytic OSG scenes in tests and rendering them.
#include "core/renderer.h"

#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Group>
#include <osg/LightSource>
#include <osg/Material>

#include <string>

namespace specula::test {

/// A quad in the plane z = `z`, from (x0,y0) to (x1,y1), normal +Z, CCW seen from above.
osg::ref_ptr<osg::Geometry> makeQuad(float x0, float y0, float x1, float y1, float z, bool withNormals = true);
/// A Material with explicit front-and-back components and colour mode OFF.
osg::ref_ptr<osg::Material> makeMaterial(osg::Vec4 ambient, osg::Vec4 diffuse, osg::Vec4 specular = {0, 0, 0, 1},
                                         float shininess = 0, osg::Vec4 emission = {0, 0, 0, 1});
/// A LightSource with light `num` at `pos` (w=0: directional), enabled on `enableOn`.
osg::ref_ptr<osg::LightSource> makeLight(int num, osg::Vec4 pos, osg::Vec4 diffuse, osg::Vec4 specular,
                                         osg::Vec4 ambient, osg::StateSet* enableOn);

/// Prepares and renders a graph; returns the image.
Image renderGraph(osg::Node* root, const RenderSettings& s, RayCounts* rays = nullptr);
/// The 8-bit value of a channel as the tracer writes it.
int byteOf(float v);
/// Absolute path of a file in the repository.
std::string sourcePath(const std::string& rel);
/// Runs the CLI; returns its exit code and fills `output` with stdout+stderr.
int runSpecula(const std::string& args, std::string* output = nullptr);

}  // namespace specula::test

#pragma once
/// Reading scene files through osgDB with errors that name the file and say
/// what went wrong (missing, unreadable, no plugin, plugin refused it).
#include <osg/Node>
#include <osg/ref_ptr>

#include <string>

namespace specula {

/// Throws specula::Error on failure; never returns null.
osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path);

}  // namespace specula

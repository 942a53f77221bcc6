#include "core/loader.h"

#include "core/error.h"

#include <osgDB/FileNameUtils>
#include <osgDB/ReadFile>
#include <osgDB/Registry>

#include <filesystem>
#include <fstream>

namespace specula {

osg::ref_ptr<osg::Node> loadSceneFile(const std::string& path) {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such file");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a folder, not a scene file");
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) throw Error(path + ": cannot open for reading (permissions?)");
    }
    if (fs::file_size(path, ec) == 0) throw Error(path + ": the file is empty");
    std::string ext = osgDB::getLowerCaseFileExtension(path);
    if (ext.empty()) throw Error(path + ": no file extension, so no OSG reader can be chosen");
    if (!osgDB::Registry::instance()->getReaderWriterForExtension(ext))
        throw Error(path + ": OSG has no reader for '." + ext + "' files");
    osg::ref_ptr<osgDB::Options> options = new osgDB::Options;
    osgDB::ReaderWriter::ReadResult rr = osgDB::Registry::instance()->readNode(path, options.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    if (!node) {
        std::string why = rr.message();
        if (why.empty()) {
            switch (rr.status()) {
            case osgDB::ReaderWriter::ReadResult::FILE_NOT_HANDLED: why = "the reader did not handle it"; break;
            case osgDB::ReaderWriter::ReadResult::FILE_NOT_FOUND: why = "file not found"; break;
            case osgDB::ReaderWriter::ReadResult::ERROR_IN_READING_FILE: why = "error while reading"; break;
            default: why = "it holds no scene graph"; break;
            }
        }
        throw Error(path + ": OSG could not read the scene: " + why);
    }
    return node;
}

}  // namespace specula

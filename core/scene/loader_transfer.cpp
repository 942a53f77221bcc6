// The graph across the process boundary: the worker writes what it read as
// .osgb with the image data embedded into an unlinked temporary file the
// program handed it; the program reads that well-formed stream back with the
// .osgb reader, which is far less exposed than the reader of the original
// format, and reads no other file while it does.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ext/stdio_filebuf.h>
#include <istream>
#include <osgDB/Registry>
#include <ostream>

#include "core/base/error.h"
#include "core/scene/loader_parts.h"

namespace specula::loading {

void writeGraphForParent(const osg::Node& node, int dataFd, const std::string& path) {
    osgDB::ReaderWriter* rw = osgDB::Registry::instance()->getReaderWriterForExtension("osgb");
    if (!rw) throw Error(path + ": OSG has no .osgb writer to pass the scene back from the loader process");
    osg::ref_ptr<osgDB::Options> wo = new osgDB::Options("WriteImageHint=IncludeData");
    // The binary writer seeks back to fill in block sizes, so it writes
    // to a file (unlinked, shared with the parent), not to a pipe.
    __gnu_cxx::stdio_filebuf<char> buf(dataFd, std::ios::out | std::ios::binary);
    std::ostream os(&buf);
    errno = 0;
    osgDB::ReaderWriter::WriteResult wr = rw->writeNode(node, os, wo.get());
    os.flush();
    if (!wr.success() || !os.good())
        throw Error(path + ": could not pass the scene back from the loader process: " +
                    (errno                  ? std::string(std::strerror(errno))
                     : wr.message().empty() ? std::string("the .osgb writer failed")
                                            : wr.message()));
}

osg::ref_ptr<osg::Node> readGraphFromWorker(osgDB::ReaderWriter& osgb, int dataFd, const std::string& path,
                                            std::vector<ScriptCallback>& scripts) {
    osg::ref_ptr<osgDB::Options> ro = new osgDB::Options;
    ro->setReadFileCallback(new NoFiles);
    ::lseek(dataFd, 0, SEEK_SET);
    __gnu_cxx::stdio_filebuf<char> buf(dataFd, std::ios::in | std::ios::binary);  // closes dataFd
    std::istream in(&buf);
    osgDB::ReaderWriter::ReadResult rr = osgb.readNode(in, ro.get());
    osg::ref_ptr<osg::Node> node = rr.getNode();
    if (!node) throw Error(path + ": could not take over the scene from the loader process: " + readFailure(rr));
    // The worker removed them; whatever it sent, none stays to be run here.
    stripScriptCallbacks(node.get(), scripts);
    return node;
}

}  // namespace specula::loading

#include "core/scene/photorealism.h"

#include <cmath>
#include <osg/UserDataContainer>
#include <osg/ValueObject>
#include <sstream>

#include "core/base/error.h"

namespace specula {

void PhotorealismFlags::inheritFrom(const PhotorealismFlags& parent) {
    if (!reflectiveColor) reflectiveColor = parent.reflectiveColor;
    if (!castShadow) castShadow = parent.castShadow;
    if (!refractiveIndex) refractiveIndex = parent.refractiveIndex;
    if (!transmissiveColor) transmissiveColor = parent.transmissiveColor;
}

namespace {

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return "";
    size_t e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

std::vector<float> parseNumbers(const std::string& text, bool& ok) {
    std::istringstream in(text);
    std::vector<float> v;
    std::string tok;
    ok = true;
    while (in >> tok) {
        char* end = nullptr;
        float f = std::strtof(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0' || !std::isfinite(f)) {
            ok = false;
            return v;
        }
        v.push_back(f);
    }
    return v;
}

Vec3 colorValue(const std::vector<float>& v, const std::string& where, const std::string& key, bool ok) {
    if (!ok || v.size() != 3) throw Error(where + ": Photorealism: Material." + key + " needs three numbers R G B");
    for (float c : v)
        if (c < 0.f) throw Error(where + ": Photorealism: Material." + key + " has a negative component");
    return {v[0], v[1], v[2]};
}

}  // namespace

bool parsePhotorealismString(const std::string& rawText, const std::string& where, PhotorealismFlags& flags,
                             std::vector<std::string>* warnings) {
    std::string text = trim(rawText);
    const std::string prefix = "Photorealism";
    if (text.compare(0, prefix.size(), prefix) != 0) return false;
    size_t i = prefix.size();
    // Accept "Photorealism: Material.key" and the thesis's
    // "Photorealism::Material.key", with any spacing after the colons.
    while (i < text.size() && text[i] == ':') ++i;
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t')) ++i;
    const std::string mat = "Material.";
    if (text.compare(i, mat.size(), mat) != 0) {
        if (warnings) warnings->push_back(where + ": ignored Photorealism string without 'Material.': '" + text + "'");
        return true;
    }
    i += mat.size();
    size_t keyEnd = text.find_first_of(" \t", i);
    std::string key = text.substr(i, keyEnd == std::string::npos ? std::string::npos : keyEnd - i);
    std::string values = keyEnd == std::string::npos ? "" : text.substr(keyEnd);
    bool ok = true;
    std::vector<float> v = parseNumbers(values, ok);
    if (key == "reflectiveColor") {
        flags.reflectiveColor = colorValue(v, where, key, ok);
    } else if (key == "transmissiveColor") {
        flags.transmissiveColor = colorValue(v, where, key, ok);
    } else if (key == "castShadow") {
        if (!ok || v.size() != 1 || (v[0] != 0.f && v[0] != 1.f))
            throw Error(where + ": Photorealism: Material.castShadow needs 0 or 1, got '" + trim(values) + "'");
        flags.castShadow = v[0] != 0.f;
    } else if (key == "refractiveIndex") {
        if (!ok || v.size() != 1 || !(v[0] > 0.f) || v[0] > 10.f)
            throw Error(where + ": Photorealism: Material.refractiveIndex needs one number in (0, 10], got '" +
                        trim(values) + "'");
        flags.refractiveIndex = v[0];
    } else if (warnings) {
        warnings->push_back(where + ": ignored unknown key Photorealism: Material." + key);
    }
    return true;
}

PhotorealismFlags readPhotorealismFlags(const osg::Object& object, const std::string& where,
                                        std::vector<std::string>* warnings) {
    PhotorealismFlags flags;
    const osg::UserDataContainer* udc = object.getUserDataContainer();
    if (!udc) return flags;
    for (const std::string& d : udc->getDescriptions()) parsePhotorealismString(d, where, flags, warnings);
    for (unsigned i = 0; i < udc->getNumUserObjects(); ++i) {
        auto* sv = dynamic_cast<const osg::StringValueObject*>(udc->getUserObject(i));
        if (!sv) continue;
        // Either the whole string is the value, or the key is the object's name.
        if (!parsePhotorealismString(sv->getValue(), where, flags, warnings))
            parsePhotorealismString(sv->getName() + " " + sv->getValue(), where, flags, warnings);
    }
    return flags;
}

PhotorealismFlags effectivePhotorealismFlags(const osg::NodePath& path, const std::string& where,
                                             std::vector<std::string>* warnings) {
    PhotorealismFlags flags;
    for (auto it = path.rbegin(); it != path.rend(); ++it)
        flags.inheritFrom(readPhotorealismFlags(**it, where, warnings));
    return flags;
}

}  // namespace specula

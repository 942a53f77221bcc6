#include "panels/transform_panel.h"

#include <imgui.h>

#include <cmath>
#include <osg/PositionAttitudeTransform>

#include "app/gui/layout.h"
#include "app/gui/scene_edits.h"
#include "app/gui/widgets.h"

namespace specula::gui::transform_panel {

namespace {

std::string nodeName(const osg::Node* n) {
    return n->getName().empty() ? std::string("(unnamed ") + n->className() + ")" : n->getName();
}

/// What a PositionAttitudeTransform's parts are relative to: its pivot comes first.
osg::Matrixd pivotOf(const osg::Transform& t) {
    if (auto* pat = dynamic_cast<const osg::PositionAttitudeTransform*>(&t))
        return osg::Matrixd::translate(-pat->getPivotPoint());
    return osg::Matrixd::identity();
}

void setRotationFields(TransformFields& f, const osg::Quat& q) {
    const osg::Vec3d e = specula::eulerFromRotation(q);
    for (int i = 0; i < 3; ++i) f.euler[i] = e[i];
    double angle = 0;
    osg::Vec3d axis(0, 0, 1);
    q.getRotate(angle, axis);
    if (axis.length2() == 0) axis.set(0, 0, 1);
    f.angle = osg::RadiansToDegrees(angle);
    for (int i = 0; i < 3; ++i) f.axis[i] = axis[i];
}

bool drag3(const char* label, double* v, float speed, const char* tip) {
    const bool changed = ImGui::DragScalarN(label, ImGuiDataType_Double, v, 3, speed, nullptr, nullptr, "%.4g");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", tip);
    noteControl(label);
    return changed;
}

const char* kEditTip =
    " A scene edit, not a render setting: no command-line flag sets it; Edit > Undo takes it back and "
    "File > Save keeps it in the .osgt.";

}  // namespace

void fillFields(TransformFields& f, const osg::Transform& t) {
    f.node = &t;
    f.filledFrom = specula::localMatrix(t);
    TransformParts p;
    osg::Matrixd parts = osg::Matrixd::inverse(pivotOf(t)) * f.filledFrom;
    f.decomposable = specula::decomposeTransform(parts, p);
    if (!f.decomposable) {  // a shear: translation stays editable, the rest is shown as the matrix
        p = TransformParts{};
        p.translation = parts.getTrans();
    }
    for (int i = 0; i < 3; ++i) {
        f.translation[i] = p.translation[i];
        f.scale[i] = p.scale[i];
    }
    setRotationFields(f, p.rotation);
}

namespace {

TransformParts fieldsParts(const TransformFields& f) {
    TransformParts p;
    p.translation.set(f.translation[0], f.translation[1], f.translation[2]);
    p.scale.set(f.scale[0], f.scale[1], f.scale[2]);
    if (f.axisAngle) {
        const osg::Vec3d axis(f.axis[0], f.axis[1], f.axis[2]);
        const double len = axis.length();
        // A zero axis is no rotation; NaN goes through to be refused.
        p.rotation = len == 0 ? osg::Quat() : osg::Quat(osg::DegreesToRadians(f.angle), axis / len);
    } else {
        p.rotation = specula::rotationFromEuler(osg::Vec3d(f.euler[0], f.euler[1], f.euler[2]));
    }
    return p;
}

}  // namespace

osg::Matrixd fieldsMatrix(const TransformFields& f, const osg::Transform& t) {
    if (!f.decomposable) {
        // Only the translation row changes; the sheared upper 3x3 stays as it is.
        osg::Matrixd m = osg::Matrixd::inverse(pivotOf(t)) * specula::localMatrix(t);
        m.setTrans(f.translation[0], f.translation[1], f.translation[2]);
        return pivotOf(t) * m;
    }
    return pivotOf(t) * specula::composeTransform(fieldsParts(f));
}

bool submitFields(AppState& app, Commands& cmd, osg::Transform& t) {
    TransformFields& f = app.transformFields;
    try {
        TransformParts p = fieldsParts(f);
        if (!f.decomposable) {  // only the translation is edited
            p.scale.set(1, 1, 1);
            p.rotation = osg::Quat();
        }
        specula::checkTransformParts(t, p);
    } catch (const std::exception& e) {
        app.transformError = e.what();
        app.log.error(e.what());
        return false;
    }
    // The fields stay as typed while the node takes them; a refused matrix
    // leaves the node's unequal to them, so the next frame shows the node's.
    f.filledFrom = fieldsMatrix(f, t);
    cmd.editTransform(&t, f.filledFrom, "transform");
    return true;
}

void draw(AppState& app, Commands& cmd) {
    if (!ImGui::Begin("Transform", &app.panels.transform)) {
        ImGui::End();
        return;
    }
    if (!app.hasScene()) {
        ImGui::TextDisabled("No scene loaded");
        ImGui::End();
        return;
    }
    osg::NodePath path;
    osg::Transform* t =
        app.selection.empty() ? nullptr : specula::nearestEditableTransform(app.selection.nodePath(), &path);
    if (!t) {
        ImGui::TextWrapped(
            "Select a MatrixTransform or PositionAttitudeTransform, or a node under one, in the Scene panel or by "
            "clicking the Result view. In the GL view, Ctrl + left drag then moves it in the view plane.");
        app.transformFields.node = nullptr;
        ImGui::End();
        return;
    }
    ImGui::Text("%s  %s", nodeName(t).c_str(), t->className());
    if (t != app.selection.node())
        ImGui::TextDisabled("the nearest transform above %s", nodeName(app.selection.node()).c_str());
    if (t->getReferenceFrame() != osg::Transform::RELATIVE_RF)
        ImGui::TextDisabled("ABSOLUTE_RF: the values are in world coordinates");
    TransformFields& f = app.transformFields;
    if (f.node != t || specula::localMatrix(*t) != f.filledFrom) fillFields(f, *t);

    bool changed = false;
    pushItemWidthForLabel("rotation XYZ (deg)");
    changed |= drag3("translation", f.translation, 0.01f,
                     (std::string("Local translation (in the parent's frame).") + kEditTip).c_str());
    if (f.decomposable) {
        int mode = f.axisAngle ? 1 : 0;
        if (ImGui::RadioButton("Euler XYZ", mode == 0)) mode = 0;
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("Rotation as degrees about X, then Y, then Z (the parent's axes).");
        ImGui::SameLine();
        if (ImGui::RadioButton("axis / angle", mode == 1)) mode = 1;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("Rotation as an axis and the degrees about it.");
        f.axisAngle = mode == 1;
        if (!f.axisAngle) {
            changed |= drag3("rotation XYZ (deg)", f.euler, 0.5f,
                             (std::string("Degrees about X, then Y, then Z.") + kEditTip).c_str());
        } else {
            changed |= drag3("axis", f.axis, 0.01f,
                             (std::string("The rotation axis (normalised when applied).") + kEditTip).c_str());
            changed |= ImGui::DragScalar("angle (deg)", ImGuiDataType_Double, &f.angle, 0.5f, nullptr, nullptr, "%.4g");
            if (ImGui::IsItemHovered())
                ImGui::SetTooltip("%s", (std::string("Degrees about the axis.") + kEditTip).c_str());
        }
        changed |=
            drag3("scale", f.scale, 0.005f,
                  (std::string("Scale along the local axes; 0 is refused (it would flatten the subtree).") + kEditTip)
                      .c_str());
    } else {
        ImGui::TextWrapped("The matrix has a shear: only its translation is editable here.");
    }
    ImGui::PopItemWidth();
    if (ImGui::TreeNode("local matrix")) {
        const osg::Matrixd m = specula::localMatrix(*t);
        for (int r = 0; r < 4; ++r) ImGui::Text("%10.4g %10.4g %10.4g %10.4g", m(r, 0), m(r, 1), m(r, 2), m(r, 3));
        ImGui::TreePop();
    }
    if (!app.transformError.empty()) {
        ImGui::PushTextWrapPos(0.f);
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", app.transformError.c_str());
        ImGui::PopTextWrapPos();
        noteText("Transform.error", app.transformError);
    }
    if (changed) submitFields(app, cmd, *t);
    ImGui::End();
}

}  // namespace specula::gui::transform_panel

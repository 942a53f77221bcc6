#include "app/gui/file_dialog.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace specula::gui {

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string normalised(const std::string& path) {
    std::error_code ec;
    fs::path p = fs::absolute(path.empty() ? fs::path(".") : fs::path(path), ec);
    if (ec) return path;
    p = p.lexically_normal();
    std::string s = p.string();
    while (s.size() > 1 && s.back() == '/') s.pop_back();
    return s;
}

}  // namespace

std::string defaultFileName(const std::string& scenePath, const std::string& what, const std::string& ext,
                            std::time_t t) {
    std::string stem = scenePath.empty() ? std::string("untitled") : fs::path(scenePath).stem().string();
    if (stem.empty()) stem = "untitled";
    std::tm tm{};
    localtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
    return stem + (what.empty() ? "" : "-" + what) + "-" + stamp + ext;
}

void FileDialog::open(FileAction action, const std::string& title, Mode mode, const std::string& folder,
                      const std::string& name, std::vector<std::string> extensions) {
    m_action = action;
    m_title = title;
    m_mode = mode;
    m_name = name;
    m_extensions = std::move(extensions);
    for (std::string& e : m_extensions) e = lower(e);
    m_confirm = false;
    m_justChosen = false;
    m_chosen.clear();
    m_error.clear();
    m_extras = nullptr;
    std::error_code ec;
    if (!setFolder(folder.empty() || !fs::is_directory(folder, ec) ? fs::current_path(ec).string() : folder))
        setFolder("/");
    m_error.clear();
    m_open = true;
    m_popupPending = true;
}

bool FileDialog::setFolder(const std::string& path) {
    const std::string abs = normalised(path);
    std::error_code ec;
    if (!fs::is_directory(abs, ec)) {
        m_error = abs + ": not a folder";
        m_folderField = m_folder;
        return false;
    }
    fs::directory_iterator it(abs, ec);
    if (ec) {
        m_error = abs + ": cannot list: " + ec.message();
        m_folderField = m_folder;
        return false;
    }
    m_folder = abs;
    m_folderField = abs;
    m_error.clear();
    m_confirm = false;
    refresh();
    return true;
}

void FileDialog::refresh() {
    m_entries.clear();
    std::error_code ec;
    for (fs::directory_iterator it(m_folder, ec), end; !ec && it != end; it.increment(ec)) {
        Entry e;
        e.name = it->path().filename().string();
        if (e.name.empty() || e.name[0] == '.') continue;  // hidden files and folders
        std::error_code ec2;
        e.folder = it->is_directory(ec2);
        if (!e.folder && !m_extensions.empty()) {
            const std::string ext = lower(it->path().extension().string());
            if (std::find(m_extensions.begin(), m_extensions.end(), ext) == m_extensions.end()) continue;
        }
        m_entries.push_back(e);
    }
    std::sort(m_entries.begin(), m_entries.end(), [](const Entry& a, const Entry& b) {
        if (a.folder != b.folder) return a.folder;
        return a.name < b.name;
    });
}

void FileDialog::up() {
    const fs::path parent = fs::path(m_folder).parent_path();
    if (!parent.empty() && parent.string() != m_folder) setFolder(parent.string());
}

bool FileDialog::enter(const std::string& childFolder) {
    return setFolder((fs::path(m_folder) / childFolder).string());
}

std::string FileDialog::target() const {
    if (m_name.empty()) return m_folder;
    if (m_name[0] == '/') return normalised(m_name);
    return normalised((fs::path(m_folder) / m_name).string());
}

void FileDialog::choose(const std::string& path) {
    m_chosen = path;
    m_justChosen = true;
    m_confirm = false;
    m_error.clear();
}

bool FileDialog::accept() {
    m_error.clear();
    const std::string t = target();
    std::error_code ec;
    if (m_name.empty()) {
        m_error = "give a file name";
        return false;
    }
    if (fs::is_directory(t, ec)) {  // a folder typed or picked: go there
        if (setFolder(t)) m_name.clear();
        return false;
    }
    if (m_mode == Mode::Open) {
        if (!fs::exists(t, ec)) {
            m_error = t + ": no such file";
            return false;
        }
        choose(t);
        return true;
    }
    if (!fs::is_directory(fs::path(t).parent_path(), ec)) {
        m_error = fs::path(t).parent_path().string() + ": no such folder";
        return false;
    }
    if (fs::exists(t, ec)) {
        m_confirm = true;  // nothing is replaced without asking
        return false;
    }
    choose(t);
    return true;
}

void FileDialog::confirmOverwrite() {
    if (m_confirm) choose(target());
}

void FileDialog::close() {
    m_open = false;
    m_confirm = false;
    m_popupPending = false;
}

bool FileDialog::draw() {
    if (m_popupPending) {
        ImGui::OpenPopup(m_title.c_str());
        m_popupPending = false;
    }
    if (!ImGui::BeginPopupModal(m_title.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return false;
    if (!m_open) {  // closed by the caller after a successful action
        ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
        return false;
    }
    m_justChosen = false;
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    const float width = std::max(300.f, std::min(640.f, display.x - 60.f));
    const float listHeight = std::max(80.f, std::min(260.f, display.y - 300.f));

    if (ImGui::SmallButton("Up")) up();
    ImGui::SameLine();
    if (ImGui::SmallButton("Home"))
        if (const char* h = std::getenv("HOME")) setFolder(h);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(width - ImGui::GetCursorPosX());
    if (ImGui::InputText("##folder", &m_folderField, ImGuiInputTextFlags_EnterReturnsTrue)) setFolder(m_folderField);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("the folder (type a path and press Enter)");

    ImGui::BeginChild("entries", ImVec2(width, listHeight), true);
    std::string enterFolder;
    bool acceptNow = false;
    for (const Entry& e : m_entries) {
        const std::string label = e.folder ? e.name + "/" : e.name;
        const bool selected = !e.folder && e.name == m_name;
        if (ImGui::Selectable(label.c_str(), selected, ImGuiSelectableFlags_AllowDoubleClick)) {
            if (e.folder) {
                if (ImGui::IsMouseDoubleClicked(0)) enterFolder = e.name;
            } else {
                m_name = e.name;
                m_confirm = false;
                if (ImGui::IsMouseDoubleClicked(0)) acceptNow = true;
            }
        }
    }
    if (m_entries.empty()) ImGui::TextDisabled("(empty)");
    ImGui::EndChild();
    if (!enterFolder.empty()) enter(enterFolder);

    ImGui::SetNextItemWidth(width - ImGui::CalcTextSize("name").x - ImGui::GetStyle().ItemInnerSpacing.x);
    if (ImGui::InputText("name", &m_name, ImGuiInputTextFlags_EnterReturnsTrue)) acceptNow = true;
    if (ImGui::IsItemEdited()) m_confirm = false;
    ImGui::TextDisabled("%s", target().c_str());
    if (m_extras) m_extras();
    if (!m_error.empty()) {
        ImGui::PushTextWrapPos(width);
        ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", m_error.c_str());
        ImGui::PopTextWrapPos();
    }
    if (m_confirm) {
        ImGui::TextColored(ImVec4(1, 0.8f, 0.3f, 1), "%s exists. Replace it?", target().c_str());
        if (ImGui::Button("Replace")) confirmOverwrite();
        ImGui::SameLine();
        if (ImGui::Button("Keep it")) declineOverwrite();
    } else {
        if (ImGui::Button(m_mode == Mode::Open ? "Open" : "Save") || acceptNow) accept();
        ImGui::SameLine();
        if (ImGui::Button("Cancel")) {
            close();
            ImGui::CloseCurrentPopup();
        }
    }
    ImGui::EndPopup();
    return m_justChosen;
}

}  // namespace specula::gui

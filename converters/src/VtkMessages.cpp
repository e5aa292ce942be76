// VTK's messages during a read (see VtkMessages.hpp).
#include "VtkMessages.hpp"

#include <algorithm>
#include <mutex>
#include <utility>
#include <vtkExecutive.h>
#include <vtkLogger.h>
#include <vtkObjectFactory.h>
#include <vtkOutputWindow.h>
#include <vtkSmartPointer.h>

namespace tsfsl::detail::vtk {

std::string cleanVtkMessage(std::string_view raw) {
    std::string text;
    std::size_t pos = 0;
    while (pos < raw.size()) {
        std::size_t end = raw.find('\n', pos);
        if (end == std::string_view::npos) end = raw.size();
        std::string_view line = raw.substr(pos, end - pos);
        pos = end + 1;
        if (line.starts_with("ERROR: In ") || line.starts_with("Warning: In ") ||
            line.starts_with("Generic Warning: In "))
            continue;
        // "ClassName (0x...): message"
        if (const std::size_t at = line.find(" (0x"); at != std::string_view::npos) {
            if (const std::size_t close = line.find("): ", at); close != std::string_view::npos)
                line.remove_prefix(close + 3);
        }
        for (char c : line) {
            const bool space = c == ' ' || c == '\t' || c == '\r';
            if (space && (text.empty() || text.back() == ' ')) continue;
            text += space ? ' ' : c;
        }
        if (!text.empty() && text.back() != ' ') text += ' ';
    }
    while (!text.empty() && text.back() == ' ')
        text.pop_back();
    return text;
}

void VtkMessages::add(const char* raw) {
    if (!raw) return;
    std::string t = cleanVtkMessage(raw);
    if (t.empty() || std::find(texts.begin(), texts.end(), t) != texts.end()) return;
    texts.push_back(std::move(t));
}

std::string VtkMessages::joined() const {
    std::vector<std::string> said, failures;
    for (const std::string& t : texts) {
        const std::size_t at = t.find(" returned failure for request");
        if (t.starts_with("Algorithm ") && at != std::string::npos) {
            std::string who = t.substr(10, at - 10);
            if (const std::size_t p = who.find("(0x"); p != std::string::npos) who.resize(p);
            failures.push_back(who + " failed");
        } else {
            said.push_back(t);
        }
    }
    std::string s;
    for (const std::string& t : said.empty() ? failures : said)
        s += (s.empty() ? "" : "; ") + t;
    return s;
}

namespace {

// The read in progress on this thread, if any.
thread_local VtkMessages* tCurrentRead = nullptr;

// Process-wide output window that hands the messages of a read in progress to that read and
// passes everything else on to the window that was installed before. This catches what no
// observer sees: messages of VTK's internal objects (the executive, the XML parser, the readers
// of a multiblock's pieces) and generic warnings without an object.
class RoutingOutputWindow : public vtkOutputWindow {
public:
    static RoutingOutputWindow* New();

    void DisplayText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayText(t);
    }
    void DisplayErrorText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayErrorText(t);
    }
    void DisplayWarningText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayWarningText(t);
    }
    void DisplayGenericWarningText(const char* t) override {
        if (!capture(t) && previous_) previous_->DisplayGenericWarningText(t);
    }
    void DisplayDebugText(const char* t) override {
        if (previous_) previous_->DisplayDebugText(t);
    }
    void setPrevious(vtkOutputWindow* w) { previous_ = w; }

private:
    static bool capture(const char* t) {
        if (!tCurrentRead) return false;
        tCurrentRead->add(t);
        return true;
    }
    vtkSmartPointer<vtkOutputWindow> previous_;

public:
    // VTK's type boilerplate; last, as it ends without a ';'.
    vtkTypeMacro(RoutingOutputWindow, vtkOutputWindow)
};
vtkStandardNewMacro(RoutingOutputWindow);

void installRoutingOutputWindow() {
    static std::once_flag once;
    std::call_once(once, [] {
        vtkSmartPointer<vtkOutputWindow> previous = vtkOutputWindow::GetInstance();
        if (RoutingOutputWindow::SafeDownCast(previous)) return;
        auto window = vtkSmartPointer<RoutingOutputWindow>::New();
        window->setPrevious(previous);
        vtkOutputWindow::SetInstance(window);
    });
}

// VTK 9 hands every message without an observer to vtkLogger, which prints it to stderr before
// (and besides) the output window sees it. While any read runs, vtkLogger's stderr output is
// off; the output window still gets every message.
class LoggerSilence {
public:
    static void begin() {
        const std::lock_guard lock(mutex_);
        if (depth_++ == 0) {
            saved_ = vtkLogger::GetCurrentVerbosityCutoff();
            vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
        }
    }
    static void end() {
        const std::lock_guard lock(mutex_);
        if (--depth_ == 0) vtkLogger::SetStderrVerbosity(saved_);
    }

private:
    static inline std::mutex mutex_;
    static inline int depth_ = 0;
    static inline vtkLogger::Verbosity saved_ = vtkLogger::VERBOSITY_WARNING;
};

} // namespace

MessageCapture::MessageCapture() : outer_(tCurrentRead) {
    LoggerSilence::begin();
    installRoutingOutputWindow();
    tCurrentRead = &messages_;
}

MessageCapture::~MessageCapture() {
    tCurrentRead = outer_;
    LoggerSilence::end();
}

void observe(vtkAlgorithm* reader, MessageObserver* observer) {
    reader->AddObserver(vtkCommand::ErrorEvent, observer);
    reader->AddObserver(vtkCommand::WarningEvent, observer);
    if (vtkExecutive* exec = reader->GetExecutive()) {
        exec->AddObserver(vtkCommand::ErrorEvent, observer);
        exec->AddObserver(vtkCommand::WarningEvent, observer);
    }
}

} // namespace tsfsl::detail::vtk

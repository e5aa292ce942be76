// VTK's complaints during a read, collected. VTK prints errors and warnings rather than throwing
// them; for the duration of a read they go to that read (observers on the reader, plus a
// process-wide output window that routes this thread's messages to the read in progress), so
// that the importer can turn them into an ImportError. Internal to converters/.
#pragma once

#include <string>
#include <string_view>
#include <vector>
#include <vtkAlgorithm.h>
#include <vtkCommand.h>

namespace tsfsl::detail::vtk {

// Turns "ERROR: In ./IO/XML/vtkXMLReader.cxx, line 521\nvtkXMLUnstructuredGridReader (0x55..):
// Error parsing input file.\n\n" into "Error parsing input file." (the source location and the
// object address mean nothing to a user).
std::string cleanVtkMessage(std::string_view raw);

// What VTK said during one read: errors and warnings alike (a reader warns about data it could
// not read, e.g. "Error reading binary data!", and then goes on), cleaned, without repeats.
struct VtkMessages {
    std::vector<std::string> texts;

    void add(const char* raw);
    [[nodiscard]] bool empty() const { return texts.empty(); }
    // The messages joined by "; ". The executive's "Algorithm X(0x..) returned failure for
    // request: vtkInformation (...) Debug: Off ..." follows the reader's own message and only
    // dumps pipeline state: it is left out, or cut to "X failed" when nothing else was said.
    [[nodiscard]] std::string joined() const;
};

// Collects VTK's messages while alive (one per read; reads on other threads are unaffected).
// While any capture is alive, vtkLogger's own printing to stderr is off.
class MessageCapture {
public:
    MessageCapture();
    ~MessageCapture();
    MessageCapture(const MessageCapture&) = delete;
    MessageCapture& operator=(const MessageCapture&) = delete;

    [[nodiscard]] VtkMessages& messages() { return messages_; }

private:
    VtkMessages messages_;
    VtkMessages* outer_;
};

// Error and warning observer for a reader (VTK then calls it instead of the output window).
class MessageObserver : public vtkCommand {
public:
    static MessageObserver* New() { return new MessageObserver; }
    void Execute(vtkObject*, unsigned long, void* callData) override {
        if (sink) sink->add(static_cast<const char*>(callData));
    }
    VtkMessages* sink = nullptr;
};

// Attaches `observer` to the errors and warnings of `reader` and of its executive.
void observe(vtkAlgorithm* reader, MessageObserver* observer);

} // namespace tsfsl::detail::vtk

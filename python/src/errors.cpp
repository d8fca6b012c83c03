// The library's error hierarchy (include/oe3d/core/error.h) as Python exceptions, each also a
// subclass of the built-in exception a Python caller expects: a bad value or a bad file is a
// ValueError, a file the system refused an OSError, a busy memory a TimeoutError.
#include <exception>

#include "bindings.h"
#include "oe3d/core/error.h"

namespace oe3d::python {
namespace {

PyObject* error = nullptr;
PyObject* invalid_argument = nullptr;
PyObject* invalid_input = nullptr;
PyObject* io_error = nullptr;
PyObject* format_error = nullptr;
PyObject* busy_error = nullptr;

PyObject* NewException(py::module_& m, const char* name, const char* doc, py::tuple bases) {
    const std::string qualified = std::string("oe3d.") + name;
    PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
    if (type == nullptr) throw py::error_already_set();
    m.add_object(name, py::handle(type));  // the module keeps a reference; so does `type`
    return type;
}

}  // namespace

void BindErrors(py::module_& m) {
    const py::handle exception(PyExc_Exception);
    error = NewException(m, "Error",
                         "Base of every oe3d error; str(e) is the library's one-line message, "
                         "naming the file where there is one.",
                         py::make_tuple(exception));
    const py::handle base(error);
    invalid_argument = NewException(
        m, "InvalidArgument",
        "A parameter that cannot work (a zero voxel size, an unknown method); a ValueError.",
        py::make_tuple(base, py::handle(PyExc_ValueError)));
    invalid_input = NewException(m, "InvalidInput",
                                 "Data that cannot be used (a cloud with too few finite points, "
                                 "a file that is not a cloud); a ValueError.",
                                 py::make_tuple(base, py::handle(PyExc_ValueError)));
    format_error = NewException(m, "FormatError",
                                "A file whose contents are not what its format says (a "
                                "truncated PCD, a file that is not a memory); a ValueError.",
                                py::make_tuple(base, py::handle(PyExc_ValueError)));
    io_error = NewException(m, "IoError",
                            "The operating system refused (a missing file, a failed write); an "
                            "OSError.",
                            py::make_tuple(base, py::handle(PyExc_OSError)));
    busy_error = NewException(m, "BusyError",
                              "Another process held the memory's write lock past the timeout; "
                              "a TimeoutError.",
                              py::make_tuple(base, py::handle(PyExc_TimeoutError)));

    py::register_exception_translator([](std::exception_ptr thrown) {
        try {
            if (thrown) std::rethrow_exception(thrown);
        } catch (const BusyError& e) {
            PyErr_SetString(busy_error, e.what());
        } catch (const InvalidArgument& e) {
            PyErr_SetString(invalid_argument, e.what());
        } catch (const InvalidInput& e) {
            PyErr_SetString(invalid_input, e.what());
        } catch (const FormatError& e) {
            PyErr_SetString(format_error, e.what());
        } catch (const IoError& e) {
            PyErr_SetString(io_error, e.what());
        } catch (const Error& e) {
            PyErr_SetString(error, e.what());
        }
    });
}

}  // namespace oe3d::python

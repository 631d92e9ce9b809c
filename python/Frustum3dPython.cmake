# What the Python binding (python/) needs, found once from the top-level CMakeLists.txt: Python 3
# with its headers and numpy, and pybind11 (Debian: python3-dev, python3-numpy, pybind11-dev).
# Sets FRUSTUM3D_PYTHON_FOUND, and FRUSTUM3D_PYTHON_MISSING to what is missing.
#
# Debian's /usr/bin/python3 unless Python3_EXECUTABLE is given: an interpreter found first on PATH
# (e.g. pyenv's) may lack Debian's numpy and pytest.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Interpreter of the frustum3d module")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module NumPy)
set(FRUSTUM3D_PYTHON_MISSING "")
if(NOT Python3_Interpreter_FOUND OR NOT Python3_Development.Module_FOUND)
    list(APPEND FRUSTUM3D_PYTHON_MISSING "Python 3 headers (python3-dev)")
endif()
if(NOT Python3_NumPy_FOUND)
    list(APPEND FRUSTUM3D_PYTHON_MISSING "numpy (python3-numpy)")
endif()
# Only after Python3: pybind11 then builds for that interpreter (and would fail without one).
if(Python3_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT pybind11_FOUND)
    list(APPEND FRUSTUM3D_PYTHON_MISSING "pybind11 (pybind11-dev)")
endif()
if(FRUSTUM3D_PYTHON_MISSING)
    set(FRUSTUM3D_PYTHON_FOUND OFF)
    list(JOIN FRUSTUM3D_PYTHON_MISSING ", " _frustum3d_missing)
    message(STATUS "frustum3d: no Python module: missing ${_frustum3d_missing} for "
                   "${Python3_EXECUTABLE} (apt-get install pybind11-dev python3-dev python3-numpy)")
else()
    set(FRUSTUM3D_PYTHON_FOUND ON)
endif()

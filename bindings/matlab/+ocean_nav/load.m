function load(libraryPath, headerPath)
%OCEAN_NAV.LOAD Loads libocean_nav into MATLAB as library 'ocean_nav' (once per session).
%   ocean_nav.load() finds the shared library through the OCEAN_NAV_LIB environment variable,
%   then $CARGO_TARGET_DIR/release and the project's target/release; the header through
%   OCEAN_NAV_HEADER, then the project's include/ocean_nav.h, then ../include beside the
%   library (an install made by scripts/install.sh).
%   ocean_nav.load(libraryPath, headerPath) uses the given files.
%   Refuses a library whose MAJOR.MINOR version differs from this binding's.
if libisloaded('ocean_nav')
    return
end
here = fileparts(mfilename('fullpath'));            % bindings/matlab/+ocean_nav
root = fullfile(here, '..', '..', '..');
if nargin < 1 || isempty(libraryPath)
    libraryPath = firstExisting({getenv('OCEAN_NAV_LIB'), ...
        targetRelease(getenv('CARGO_TARGET_DIR'), root), ...
        fullfile(root, 'target', 'release', 'libocean_nav.so')});
    if isempty(libraryPath)
        error('ocean_nav:notFound', ['libocean_nav not found: build it with `cargo build --release` ' ...
            'or set OCEAN_NAV_LIB to its path']);
    end
end
if nargin < 2 || isempty(headerPath)
    headerPath = firstExisting({getenv('OCEAN_NAV_HEADER'), ...
        fullfile(root, 'include', 'ocean_nav.h'), ...
        fullfile(fileparts(libraryPath), '..', 'include', 'ocean_nav.h')});
    if isempty(headerPath)
        error('ocean_nav:notFound', 'ocean_nav.h not found: set OCEAN_NAV_HEADER to its path');
    end
end
[notFound, ~] = loadlibrary(libraryPath, headerPath, 'alias', 'ocean_nav');
if ~isempty(notFound)
    unloadlibrary('ocean_nav');
    error('ocean_nav:notFound', 'the library lacks %s: it is older than its header', strjoin(notFound, ', '));
end
version = calllib('ocean_nav', 'ocean_nav_version');
parts = sscanf(version, '%d.%d');
if numel(parts) < 2 || any(parts(1:2)' ~= ocean_nav.abi_version())
    unloadlibrary('ocean_nav');
    error('ocean_nav:version', '%s is ocean-nav %s; this binding needs %d.%d.x', libraryPath, version, ...
        ocean_nav.abi_version());
end
end

function path = firstExisting(candidates)
path = '';
for k = 1:numel(candidates)
    if ~isempty(candidates{k}) && isfile(candidates{k})
        path = candidates{k};
        return
    end
end
end

function path = targetRelease(targetDir, root)
path = '';
if isempty(targetDir)
    return
end
if ~startsWith(targetDir, filesep)
    targetDir = fullfile(root, targetDir);
end
path = fullfile(targetDir, 'release', 'libocean_nav.so');
end

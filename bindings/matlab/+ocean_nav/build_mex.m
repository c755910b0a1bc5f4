function mexFile = build_mex(libraryDir, includeDir, outputDir)
%OCEAN_NAV.BUILD_MEX Compiles the MEX gateway (bindings/matlab/mex/ocean_nav_mex.c) against
%libocean_nav, with MATLAB's mex or GNU Octave's mkoctfile --mex, whichever runs this.
%   ocean_nav.build_mex()                      % the project's target/release and include/
%   ocean_nav.build_mex(libraryDir, includeDir, outputDir)
%   LIBRARYDIR holds libocean_nav.so (an install: PREFIX/lib; a build: target/release),
%   INCLUDEDIR ocean_nav.h (PREFIX/include); the gateway records LIBRARYDIR as its run path.
%   Returns the path of the MEX file; addpath(outputDir) to use it.
here = fileparts(mfilename('fullpath'));            % bindings/matlab/+ocean_nav
root = fullfile(here, '..', '..', '..');
if nargin < 1 || isempty(libraryDir)
    libraryDir = fullfile(root, 'target', 'release');
end
if nargin < 2 || isempty(includeDir)
    includeDir = fullfile(root, 'include');
end
if nargin < 3 || isempty(outputDir)
    outputDir = fullfile(here, '..');
end
source = fullfile(here, '..', 'mex', 'ocean_nav_mex.c');
if exist('OCTAVE_VERSION', 'builtin')
    mexFile = fullfile(outputDir, 'ocean_nav_mex.mex');
    [out, status] = mkoctfile('--mex', ['-I' includeDir], source, ['-L' libraryDir], '-locean_nav', ...
        ['-Wl,-rpath,' libraryDir], '-o', mexFile);
    if status ~= 0
        error('ocean_nav:build', 'mkoctfile failed:\n%s', out);
    end
else
    mex(['-I' includeDir], source, ['-L' libraryDir], '-locean_nav', ...
        ['LDFLAGS=$LDFLAGS -Wl,-rpath,' libraryDir], '-outdir', outputDir);
    mexFile = fullfile(outputDir, ['ocean_nav_mex.' mexext]);
end
end

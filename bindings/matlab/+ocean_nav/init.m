function init()
%OCEAN_NAV.INIT Checks that the MEX gateway ocean_nav_mex is on the path and that the library
%it is linked against has this binding's MAJOR.MINOR version (once per session).
%   Build the gateway with ocean_nav.build_mex (MATLAB's mex or GNU Octave's mkoctfile) and
%   put its output directory on the path.
persistent checked
if ~isempty(checked)
    return
end
if exist('ocean_nav_mex', 'file') ~= 3
    error('ocean_nav:notFound', ['the MEX gateway ocean_nav_mex is not on the path: build it with ' ...
        'ocean_nav.build_mex(libraryDir, includeDir, outputDir) and addpath(outputDir)']);
end
version = ocean_nav_mex('version');
parts = sscanf(version, '%d.%d');
if numel(parts) < 2 || any(parts(1:2)' ~= ocean_nav.abi_version())
    error('ocean_nav:version', 'the library is ocean-nav %s; this binding needs %d.%d.x', version, ...
        ocean_nav.abi_version());
end
checked = true;
end
